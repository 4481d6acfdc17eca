// hdgltf_make_brdf_lut OUT.inc SIZE: writes the split-sum BRDF table of the default size as C++
// source, so the GL delegate does not compute it at every start (GenerateBrdfLut at
// kBrdfLutSamples takes about a fifth of a CPU second, in the part of a render's start-up
// where the image decodes compete for the cores). Other sizes are computed at run time.
// Every value is written exactly (hexadecimal floats); a unit test compares the table with
// GenerateBrdfLut's.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ibl.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: hdgltf_make_brdf_lut OUT.inc SIZE\n");
    return 2;
  }
  const std::string out = argv[1];
  const int size = std::atoi(argv[2]);
  if (size < 2 || size > 1024) {
    std::fprintf(stderr, "hdgltf_make_brdf_lut: size %s is not in 2..1024\n", argv[2]);
    return 2;
  }
  const std::vector<glm::vec3> lut = hdgltf::gl::GenerateBrdfLut(size, hdgltf::gl::kBrdfLutSamples);
  const std::string tmp = out + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) {
    std::fprintf(stderr, "hdgltf_make_brdf_lut: cannot write %s\n", tmp.c_str());
    return 1;
  }
  std::fprintf(f, "// Generated at build time by hdgltf_make_brdf_lut (render/gl/makeBrdfLut.cpp): do not edit.\n");
  std::fprintf(f, "// GenerateBrdfLut(%d, %d): (A, B, T) per entry, row-major.\n", size, hdgltf::gl::kBrdfLutSamples);
  std::fprintf(f, "constexpr int kBakedBrdfLutSize = %d;\nconstexpr int kBakedBrdfLutSamples = %d;\n", size, hdgltf::gl::kBrdfLutSamples);
  std::fprintf(f, "constexpr float kBakedBrdfLut[%zu] = {\n", lut.size() * 3);
  for (std::size_t i = 0; i < lut.size(); ++i) {
    std::fprintf(f, "%af, %af, %af,%s", double(lut[i].x), double(lut[i].y), double(lut[i].z), i % 4 == 3 ? "\n" : " ");
  }
  std::fprintf(f, "};\n");
  const bool ok = std::fclose(f) == 0 && std::rename(tmp.c_str(), out.c_str()) == 0;
  if (!ok) {
    std::fprintf(stderr, "hdgltf_make_brdf_lut: cannot write %s\n", out.c_str());
    return 1;
  }
  return 0;
}
