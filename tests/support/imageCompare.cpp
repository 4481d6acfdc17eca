#include "imageCompare.h"

#include <cstdlib>
#include <filesystem>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

namespace hdgltf::test {
namespace fs = std::filesystem;

std::string ArtifactsDir() {
  const fs::path dir = fs::path(HDGLTF_TEST_ARTIFACTS_DIR);
  fs::create_directories(dir);
  return dir.string();
}

CompareResult CompareWithBaseline(const std::string& name, const std::string& renderedPng, const Thresholds& t) {
  CompareResult r;
  const fs::path baseline = fs::path(HDGLTF_BASELINE_DIR) / (name + ".png");
  const char* update = std::getenv("HDGLTF_UPDATE_BASELINES");
  if (update && std::string(update) == "1") {
    fs::create_directories(baseline.parent_path());
    fs::copy_file(renderedPng, baseline, fs::copy_options::overwrite_existing);
    r.message = "baseline " + baseline.string() + " written from " + renderedPng + "; unset HDGLTF_UPDATE_BASELINES and rerun";
    return r;
  }
  if (!fs::exists(baseline)) {
    r.message = "missing baseline " + baseline.string() + " (render it with HDGLTF_UPDATE_BASELINES=1, check it, commit it)";
    return r;
  }
  OIIO::ImageBuf a(renderedPng), b(baseline.string());
  if (!a.read() || !b.read()) {
    r.message = "cannot read images: " + a.geterror() + " " + b.geterror();
    return r;
  }
  if (a.spec().width != b.spec().width || a.spec().height != b.spec().height || a.nchannels() != b.nchannels()) {
    r.message = "size or channels differ from the baseline";
    return r;
  }
  const auto cmp = OIIO::ImageBufAlgo::compare(a, b, t.failPerChannel, t.failPerChannel / 4);
  // (OIIO 2.4 also raises `error` when pixels exceed the fail threshold; sizes and channels
  // were checked above, so the numbers below are always meaningful.)
  r.meanError = cmp.meanerror;
  r.maxError = cmp.maxerror;
  r.failedPixels = long(cmp.nfail);
  const double pixels = double(a.spec().width) * a.spec().height;
  r.pass = r.failedPixels <= pixels * t.maxFailedFraction && r.meanError <= t.maxMeanError;
  r.message = name + ": " + std::to_string(r.failedPixels) + " of " + std::to_string(long(pixels)) +
              " pixels over threshold, mean error " + std::to_string(r.meanError) + ", max " + std::to_string(r.maxError);
  if (!r.pass) {
    OIIO::ImageBuf diff = OIIO::ImageBufAlgo::absdiff(a, b);
    diff = OIIO::ImageBufAlgo::mul(diff, 4.0f);
    const std::string diffPath = (fs::path(ArtifactsDir()) / (name + ".diff.png")).string();
    diff.write(diffPath);
    r.message += "; diff image: " + diffPath;
  }
  return r;
}

}  // namespace hdgltf::test
