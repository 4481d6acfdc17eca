#include "digest.h"

#include <cstdio>
#include <memory>
#include <vector>

#include <openssl/evp.h>

namespace hdgltf::cli {
namespace {

struct DigestContext {
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx{EVP_MD_CTX_new(), &EVP_MD_CTX_free};
  DigestContext() {
    if (ctx) EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr);
  }
  void Update(const void* data, std::size_t size) {
    if (ctx) EVP_DigestUpdate(ctx.get(), data, size);
  }
  std::string Hex() {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    if (!ctx || EVP_DigestFinal_ex(ctx.get(), md, &len) != 1) return {};
    static const char* kHex = "0123456789abcdef";
    std::string out;
    for (unsigned int i = 0; i < len; ++i) {
      out.push_back(kHex[md[i] >> 4]);
      out.push_back(kHex[md[i] & 15]);
    }
    return out;
  }
};

}  // namespace

std::string Sha256Hex(std::string_view bytes) {
  DigestContext d;
  d.Update(bytes.data(), bytes.size());
  return d.Hex();
}

Expected<std::string> Sha256OfFile(const std::string& path) {
  std::unique_ptr<std::FILE, decltype(&std::fclose)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) return MakeError(ErrorCode::FileNotFound, "cannot open the file to hash it", path);
  DigestContext d;
  std::vector<unsigned char> block(1 << 20);
  std::size_t n = 0;
  while ((n = std::fread(block.data(), 1, block.size(), f.get())) > 0) d.Update(block.data(), n);
  if (std::ferror(f.get())) return MakeError(ErrorCode::ImageIO, "cannot read the file to hash it", path);
  return d.Hex();
}

}  // namespace hdgltf::cli
