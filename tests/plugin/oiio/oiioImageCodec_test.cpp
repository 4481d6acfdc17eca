// The image codec plugin (hdOiio) through the registry: loaded on first use only, pixels
// that survive a write and a read, header limits checked before allocating, errors that
// name the image.
#include "hdgltf/schema/pluginRegistry.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

using namespace hdgltf;
namespace fs = std::filesystem;

namespace {

fs::path TempPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("hdgltf_codec_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::vector<std::uint8_t> ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

ImageCodec& Codec() {
  auto codec = PluginRegistry::GetInstance().GetImageCodec();
  if (!codec) ADD_FAILURE() << codec.error().ToString();
  return **codec;
}

// A 5x3 RGBA image whose every channel differs, alpha included (straight, not premultiplied).
std::vector<std::uint8_t> TestRgba8() {
  std::vector<std::uint8_t> px(5 * 3 * 4);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = std::uint8_t((i * 37 + 11) % 256);
  return px;
}

}  // namespace

TEST(ImageCodec, TheRegistryLoadsTheCodecOnFirstUseOnly) {
  PluginRegistry reg({HDGLTF_PLUGIN_BUILD_DIR});
  const auto types = reg.GetTypesDerivedFrom(PluginRegistry::kImageCodecBase);
  ASSERT_EQ(types.size(), 1u);
  EXPECT_EQ(types[0].typeName, Token("OiioImageCodec"));
  EXPECT_FALSE(reg.HasImageCodec());
  EXPECT_FALSE(reg.IsLoaded(types[0].typeName));  // declared, not loaded
  auto codec = reg.GetImageCodec();
  ASSERT_TRUE(codec) << codec.error().ToString();
  EXPECT_TRUE(reg.HasImageCodec());
  EXPECT_TRUE(reg.IsLoaded(types[0].typeName));
  auto again = reg.GetImageCodec();
  ASSERT_TRUE(again);
  EXPECT_EQ(*again, *codec);  // one codec per registry
}

TEST(ImageCodec, NoCodecPluginIsOneClearErrorEveryTime) {
  const fs::path empty = TempPath("no_plugins");
  fs::create_directories(empty);
  PluginRegistry reg({empty.string()});
  for (int i = 0; i < 2; ++i) {
    auto codec = reg.GetImageCodec();
    ASSERT_FALSE(codec);
    EXPECT_EQ(codec.error().code, ErrorCode::PluginNotFound);
    EXPECT_NE(codec.error().message.find("no image codec plugin"), std::string::npos) << codec.error().message;
    EXPECT_NE(codec.error().message.find(empty.string()), std::string::npos) << codec.error().message;
  }
  EXPECT_FALSE(reg.HasImageCodec());
}

TEST(ImageCodec, PixelsSurviveAWriteAndARead) {
  ImageCodec& codec = Codec();
  // 8-bit RGBA PNG with straight alpha: decoded back bit for bit.
  const auto rgba = TestRgba8();
  ImageWriteSpec png;
  png.width = 5;
  png.height = 3;
  png.channels = 4;
  const fs::path pngPath = TempPath("straight.png");
  ASSERT_TRUE(codec.WriteFile(pngPath.string(), png, rgba.data()));
  const auto bytes = ReadBytes(pngPath);
  ImageDecodeOptions o;
  o.nameHint = "straight.png";
  o.mimeType = "image/png";
  o.colorSpace = Token("srgb_texture");
  auto decoded = codec.Decode(bytes.data(), bytes.size(), o);
  ASSERT_TRUE(decoded) << decoded.error().ToString();
  EXPECT_EQ((*decoded)->width, 5);
  EXPECT_EQ((*decoded)->height, 3);
  EXPECT_EQ((*decoded)->channels, 4);
  EXPECT_EQ((*decoded)->format, ImageData::Format::UInt8);
  EXPECT_EQ((*decoded)->colorSpace, Token("srgb_texture"));
  EXPECT_EQ((*decoded)->pixels, rgba);

  // 16-bit two-channel PNG.
  std::vector<std::uint16_t> la(4 * 2 * 2);
  for (std::size_t i = 0; i < la.size(); ++i) la[i] = std::uint16_t(i * 4099 + 7);
  ImageWriteSpec png16;
  png16.width = 4;
  png16.height = 2;
  png16.channels = 2;
  png16.format = ImageData::Format::UInt16;
  const fs::path p16 = TempPath("la16.png");
  ASSERT_TRUE(codec.WriteFile(p16.string(), png16, la.data()));
  const auto b16 = ReadBytes(p16);
  auto d16 = codec.Decode(b16.data(), b16.size(), o);
  ASSERT_TRUE(d16) << d16.error().ToString();
  EXPECT_EQ((*d16)->format, ImageData::Format::UInt16);
  ASSERT_EQ((*d16)->pixels.size(), la.size() * 2);
  EXPECT_EQ(std::memcmp((*d16)->pixels.data(), la.data(), (*d16)->pixels.size()), 0);

  // Float EXR with named channels: ReadFile gives every channel back as float.
  std::vector<float> rgbz(3 * 2 * 4);
  for (std::size_t i = 0; i < rgbz.size(); ++i) rgbz[i] = 0.125f * float(i) - 1.0f;
  ImageWriteSpec exr;
  exr.width = 3;
  exr.height = 2;
  exr.channels = 4;
  exr.format = ImageData::Format::Float32;
  exr.channelNames = {"R", "G", "B", "Z"};
  exr.attributes = {{"compression", "zip"}, {"hdgltf:test", "yes"}};
  const fs::path exrPath = TempPath("rgbz.exr");
  ASSERT_TRUE(codec.WriteFile(exrPath.string(), exr, rgbz.data()));
  auto read = codec.ReadFile(exrPath.string(), 1000);
  ASSERT_TRUE(read) << read.error().ToString();
  EXPECT_EQ(read->channels, 4);
  EXPECT_EQ(read->format, ImageData::Format::Float32);
  ASSERT_EQ(read->pixels.size(), rgbz.size() * sizeof(float));
  std::vector<float> back(rgbz.size());
  std::memcpy(back.data(), read->pixels.data(), read->pixels.size());
  EXPECT_EQ(back, rgbz);
  // The same pixels and attributes give the same bytes, also a second later (OpenImageIO
  // stamps the write's time unless the codec fixes it).
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  const fs::path exrAgain = TempPath("rgbz_again.exr");
  ASSERT_TRUE(codec.WriteFile(exrAgain.string(), exr, rgbz.data()));
  EXPECT_EQ(ReadBytes(exrPath), ReadBytes(exrAgain));
}

TEST(ImageCodec, ChecksTheHeaderBeforeAllocatingAndNamesTheImage) {
  ImageCodec& codec = Codec();
  std::vector<std::uint8_t> gray(64 * 48, 128);
  ImageWriteSpec spec;
  spec.width = 64;
  spec.height = 48;
  spec.channels = 1;
  const fs::path p = TempPath("gray.png");
  ASSERT_TRUE(codec.WriteFile(p.string(), spec, gray.data()));
  const auto bytes = ReadBytes(p);
  ImageDecodeOptions o;
  o.nameHint = "/images/7";
  o.headerOnly = true;
  auto header = codec.Decode(bytes.data(), bytes.size(), o);
  ASSERT_TRUE(header) << header.error().ToString();
  EXPECT_EQ((*header)->width, 64);
  EXPECT_TRUE((*header)->pixels.empty());
  o.headerOnly = false;
  o.maxDimension = 32;
  auto tooWide = codec.Decode(bytes.data(), bytes.size(), o);
  ASSERT_FALSE(tooWide);
  EXPECT_EQ(tooWide.error().file, "/images/7");
  EXPECT_NE(tooWide.error().message.find("outside 1..32"), std::string::npos) << tooWide.error().message;
  o.maxDimension = 16384;
  o.maxDecodedBytes = 1000;
  auto tooBig = codec.Decode(bytes.data(), bytes.size(), o);
  ASSERT_FALSE(tooBig);
  EXPECT_NE(tooBig.error().message.find("would decode to"), std::string::npos) << tooBig.error().message;
  const std::uint8_t junk[] = {0x89, 'P', 'N', 'G', 1, 2, 3, 4, 5, 6, 7, 8};
  auto bad = codec.Decode(junk, sizeof junk, o);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::ImageIO);
  EXPECT_EQ(bad.error().file, "/images/7");
  auto missing = codec.ReadFile(TempPath("nothing_here.exr").string(), 1000);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().file, TempPath("nothing_here.exr").string());
  auto huge = codec.ReadFile(p.string(), 64 * 48 - 1);
  ASSERT_FALSE(huge);
  EXPECT_NE(huge.error().message.find("larger than the limit"), std::string::npos) << huge.error().message;
}

TEST(ImageCodec, TheCanvasDrawsWhatItIsToldOnWhite) {
  ImageCodec& codec = Codec();
  auto canvas = codec.CreateCanvas(40, 20, "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf");
  ASSERT_TRUE(canvas) << canvas.error().ToString();
  const float red[3] = {1, 0, 0};
  (*canvas)->Line(0, 10, 39, 10, red);
  (*canvas)->Box(2, 2, 5, 5, red, true);
  const fs::path p = TempPath("canvas.png");
  ASSERT_TRUE((*canvas)->Write(p.string()));
  auto read = codec.ReadFile(p.string(), 1000);
  ASSERT_TRUE(read) << read.error().ToString();
  ASSERT_EQ(read->width, 40);
  auto at = [&](int x, int y, int c) {
    float v;
    std::memcpy(&v, read->pixels.data() + ((std::size_t(y) * 40 + x) * read->channels + c) * sizeof(float), sizeof v);
    return v;
  };
  EXPECT_FLOAT_EQ(at(20, 10, 0), 1.0f);  // on the line: red
  EXPECT_FLOAT_EQ(at(20, 10, 1), 0.0f);
  EXPECT_FLOAT_EQ(at(3, 3, 1), 0.0f);    // in the box
  EXPECT_FLOAT_EQ(at(20, 15, 1), 1.0f);  // elsewhere: white
  EXPECT_FALSE(codec.CreateCanvas(0, 10, ""));
}
