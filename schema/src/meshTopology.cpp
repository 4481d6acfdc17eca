#include "hdgltf/schema/meshTopology.h"

#include <cstring>

namespace hdgltf {

const char* SubdivisionSchemeName(SubdivisionScheme s) {
  switch (s) {
    case SubdivisionScheme::None: return "none";
    case SubdivisionScheme::CatmullClark: return "catmullClark";
    case SubdivisionScheme::Loop: return "loop";
    case SubdivisionScheme::Bilinear: return "bilinear";
  }
  return "?";
}

Expected<void> MeshTopology::Validate(std::size_t pointCount) const {
  std::size_t sum = 0;
  for (std::size_t f = 0; f < faceVertexCounts.size(); ++f) {
    if (faceVertexCounts[f] < 3) {
      return MakeError(ErrorCode::InvalidValue,
                       "face " + std::to_string(f) + " has " + std::to_string(faceVertexCounts[f]) + " vertices (needs >= 3)");
    }
    sum += static_cast<std::size_t>(faceVertexCounts[f]);
  }
  if (sum != faceVertexIndices.size()) {
    return MakeError(ErrorCode::InvalidValue, "faceVertexCounts sum to " + std::to_string(sum) + " but there are " +
                                                  std::to_string(faceVertexIndices.size()) + " faceVertexIndices");
  }
  for (std::size_t i = 0; i < faceVertexIndices.size(); ++i) {
    const int idx = faceVertexIndices[i];
    if (idx < 0 || static_cast<std::size_t>(idx) >= pointCount) {
      return MakeError(ErrorCode::OutOfBounds, "faceVertexIndices[" + std::to_string(i) + "] = " + std::to_string(idx) +
                                                   " is outside 0.." + std::to_string(pointCount) + ")");
    }
  }
  for (int h : holeIndices) {
    if (h < 0 || static_cast<std::size_t>(h) >= faceVertexCounts.size()) {
      return MakeError(ErrorCode::OutOfBounds, "hole index " + std::to_string(h) + " is not a face");
    }
  }
  return {};
}

std::vector<std::uint32_t> MeshTopology::Triangulate() const {
  std::vector<std::uint32_t> tris;
  std::vector<char> hole(faceVertexCounts.size(), 0);
  for (int h : holeIndices) {
    if (h >= 0 && static_cast<std::size_t>(h) < hole.size()) hole[h] = 1;
  }
  std::size_t base = 0;
  for (std::size_t f = 0; f < faceVertexCounts.size(); ++f) {
    const int n = faceVertexCounts[f];
    if (!hole[f]) {
      for (int k = 1; k + 1 < n; ++k) {
        tris.push_back(static_cast<std::uint32_t>(faceVertexIndices[base]));
        tris.push_back(static_cast<std::uint32_t>(faceVertexIndices[base + k]));
        tris.push_back(static_cast<std::uint32_t>(faceVertexIndices[base + k + 1]));
      }
    }
    base += static_cast<std::size_t>(n);
  }
  return tris;
}

namespace {
// FNV-1a over raw bytes: deterministic across runs (unlike std::hash of pointers).
void Mix(std::uint64_t& h, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
}
template <class T>
void MixVec(std::uint64_t& h, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  Mix(h, &n, sizeof n);
  if (!v.empty()) Mix(h, v.data(), v.size() * sizeof(T));
}
}  // namespace

std::uint64_t MeshTopology::ComputeHash() const {
  std::uint64_t h = 1469598103934665603ull;
  const int header[4] = {static_cast<int>(scheme), static_cast<int>(orientation),
                         static_cast<int>(subdivTags.vertexInterpolation),
                         static_cast<int>(subdivTags.faceVaryingInterpolation)};
  Mix(h, header, sizeof header);
  MixVec(h, faceVertexCounts);
  MixVec(h, faceVertexIndices);
  MixVec(h, holeIndices);
  MixVec(h, subdivTags.creaseIndices);
  MixVec(h, subdivTags.creaseLengths);
  MixVec(h, subdivTags.creaseWeights);
  MixVec(h, subdivTags.cornerIndices);
  MixVec(h, subdivTags.cornerWeights);
  return h;
}

bool MeshTopology::operator==(const MeshTopology& o) const {
  return scheme == o.scheme && orientation == o.orientation && faceVertexCounts == o.faceVertexCounts &&
         faceVertexIndices == o.faceVertexIndices && holeIndices == o.holeIndices &&
         subdivTags.vertexInterpolation == o.subdivTags.vertexInterpolation &&
         subdivTags.faceVaryingInterpolation == o.subdivTags.faceVaryingInterpolation &&
         subdivTags.creaseIndices == o.subdivTags.creaseIndices &&
         subdivTags.creaseLengths == o.subdivTags.creaseLengths &&
         subdivTags.creaseWeights == o.subdivTags.creaseWeights &&
         subdivTags.cornerIndices == o.subdivTags.cornerIndices && subdivTags.cornerWeights == o.subdivTags.cornerWeights;
}

std::vector<std::uint32_t> BasisCurvesTopology::LineSegments(std::size_t pointCount) const {
  std::vector<std::uint32_t> out;
  auto at = [&](std::size_t i) -> std::int64_t {
    if (curveIndices.empty()) return std::int64_t(i);
    return i < curveIndices.size() ? curveIndices[i] : -1;
  };
  auto add = [&](std::int64_t a, std::int64_t b) {
    if (a >= 0 && b >= 0 && std::size_t(a) < pointCount && std::size_t(b) < pointCount) {
      out.push_back(std::uint32_t(a));
      out.push_back(std::uint32_t(b));
    }
  };
  std::size_t start = 0;
  for (int count : curveVertexCounts) {
    if (count < 0) break;
    const std::size_t n = std::size_t(count);
    if (wrap == Wrap::Segmented) {
      for (std::size_t k = 0; k + 1 < n; k += 2) add(at(start + k), at(start + k + 1));
    } else {
      for (std::size_t k = 0; k + 1 < n; ++k) add(at(start + k), at(start + k + 1));
      if (wrap == Wrap::Periodic && n > 2) add(at(start + n - 1), at(start));
    }
    start += n;
  }
  return out;
}

}  // namespace hdgltf
