#include "sheen.h"

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>

#include <tbb/parallel_for.h>

#include "brdfReference.h"

namespace hdgltf::gl {
namespace {
// Quadrature of each entry (heights in cos(theta_h) x azimuths over the half circle): within
// 1e-3 of a converged 1024 x 256 one (tests/render/gl/sheen_test.cpp measures 7.6e-4).
constexpr int kHeights = 96, kAzimuths = 24;
}  // namespace

std::vector<glm::vec2> GenerateSheenAlbedoTable(int size) {
  size = std::max(size, 2);
  std::vector<glm::vec2> table(std::size_t(size) * std::size_t(size));
  tbb::parallel_for(0, size, [&](int y) {
    const double r = double(y) / (size - 1);
    std::vector<double> e(static_cast<std::size_t>(size));
    for (int x = 0; x < size; ++x) e[std::size_t(x)] = reference::SheenAlbedo(double(x) / (size - 1), r, kHeights, kAzimuths);
    for (int x = 0; x < size; ++x) {
      // Trapezoid rule over the table's own nodes in mu.
      double mean = 0.0;
      for (int k = 0; k + 1 < size; ++k) {
        const double m0 = double(k) / (size - 1), m1 = double(k + 1) / (size - 1);
        const double g0 = std::max(e[std::size_t(x)], e[std::size_t(k)]) * m0, g1 = std::max(e[std::size_t(x)], e[std::size_t(k + 1)]) * m1;
        mean += 0.5 * (g0 + g1) * (m1 - m0);
      }
      table[std::size_t(y) * std::size_t(size) + std::size_t(x)] = glm::vec2(float(e[std::size_t(x)]), float(2.0 * mean));
    }
  });
  return table;
}

const std::vector<glm::vec2>& SharedSheenAlbedoTable(int size) {
  static std::mutex mutex;
  static std::map<int, std::unique_ptr<const std::vector<glm::vec2>>> tables;
  std::lock_guard lock(mutex);
  auto& t = tables[size];
  if (!t) t = std::make_unique<const std::vector<glm::vec2>>(GenerateSheenAlbedoTable(size));
  return *t;
}

}  // namespace hdgltf::gl
