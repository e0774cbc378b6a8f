#include "slitmap/image/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <map>
#include <array>
#include <cmath>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"
#include "slitmap/util/memory_budget.h"

namespace slitmap {

namespace {

Image toImage(const OIIO::ImageSpec& spec, const std::vector<float>& px) {
  Image img(spec.width, spec.height, spec.nchannels);
  img.pixels = px;
  return img;
}

Image readWith(std::unique_ptr<OIIO::ImageInput> in, const std::string& name) {
  if (!in) throw InputError(fileMessage(name, "cannot read image: " + OIIO::geterror()));
  const OIIO::ImageSpec spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    throw InputError(fileMessage(name, "image has no pixels"));
  if (spec.depth > 1) throw InputError(fileMessage(name, "volume images are not supported"));
  checkMemory(name, "decoding this " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + " image",
              estimateDecodedImageBytes(double(spec.width) * double(spec.height), spec.nchannels));
  std::vector<float> px(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()))
    throw InputError(fileMessage(name, "cannot decode image: " + in->geterror()));
  in->close();
  Image img = toImage(spec, px);
  img.channels = spec.nchannels;
  return img;
}

bool isEncodedInteger(const OIIO::ImageSpec& spec) {
  return spec.format.basetype == OIIO::TypeDesc::UINT8 || spec.format.basetype == OIIO::TypeDesc::UINT16;
}

Image toLinearRgb(const Image& raw, bool srgb) {
  Image out(raw.width, raw.height, 3);
  for (int y = 0; y < raw.height; ++y)
    for (int x = 0; x < raw.width; ++x) {
      const float* p = raw.at(x, y);
      float* q = out.at(x, y);
      for (int c = 0; c < 3; ++c) {
        const float v = p[raw.channels >= 3 ? c : 0];  // grey (+ alpha) images replicate
        q[c] = srgb ? srgbToLinear(v) : v;
      }
    }
  return out;
}

// PNG chunk structure, checked before OpenImageIO sees the bytes: every chunk header
// (length, four-letter type) must lie inside the file with its data and CRC, up to IEND. A
// 355-byte PNG whose last tEXt chunk is cut short kept OpenImageIO 2.4 + libpng busy for
// 11.6 s (found by fuzz_texture; `oiiotool --info` takes as long); walking the headers takes
// microseconds. `at(offset, buf, len)` reads len bytes at offset, false past the end.
template <class ReadAt>
void checkPngChunks(ReadAt at, size_t size, const std::string& name) {
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  unsigned char b[8];
  if (size < 8 || !at(0, b, 8) || std::memcmp(b, kSig, 8) != 0) return;  // not a PNG: OIIO decides
  size_t off = 8;
  for (int chunk = 0;; ++chunk) {
    if (size - off < 12 || !at(off, b, 8))
      throw InputError(fileMessage(name, "truncated PNG (no IEND chunk after " + std::to_string(chunk) + " chunks)"));
    const uint32_t len = uint32_t(b[0]) << 24 | uint32_t(b[1]) << 16 | uint32_t(b[2]) << 8 | uint32_t(b[3]);
    for (int k = 4; k < 8; ++k)
      if (!std::isalpha(b[k])) throw InputError(fileMessage(name, "corrupt PNG (bad chunk type at byte " + std::to_string(off) + ")"));
    if (len > 0x7fffffffu || size_t(len) > size - off - 12)
      throw InputError(fileMessage(name, "truncated PNG (chunk " + std::string(b + 4, b + 8) + " at byte " +
                                             std::to_string(off) + " claims " + std::to_string(len) + " bytes)"));
    if (std::memcmp(b + 4, "IEND", 4) == 0) return;
    off += 12 + size_t(len);
  }
}

void checkPngFile(const std::string& path) {
  std::error_code ec;
  std::ifstream file(path, std::ios::binary);
  const auto size = std::filesystem::file_size(path, ec);
  if (!file || ec) return;  // OpenImageIO reports it
  checkPngChunks(
      [&](size_t off, unsigned char* buf, size_t len) {
        file.seekg(std::streamoff(off));
        return bool(file.read(reinterpret_cast<char*>(buf), std::streamsize(len)));
      },
      size_t(size), path);
}

}  // namespace

Image readColorTexture(const TextureRef& ref, const std::string& context) {
  const std::string name = ref.path.empty() ? context + " (embedded texture)" : ref.path;
  std::unique_ptr<OIIO::ImageInput> in;
  OIIO::Filesystem::IOMemReader mem(ref.bytes.data(), ref.bytes.size());
  if (!ref.bytes.empty()) {
    std::string ext = ref.mime == "image/jpeg" ? "jpg" : ref.mime == "image/png" ? "png" : "";
    if (ext.empty()) {  // sniff
      ext = ref.bytes.size() > 3 && ref.bytes[0] == 0xFF && ref.bytes[1] == 0xD8 ? "jpg" : "png";
    }
    const auto* data = ref.bytes.data();
    checkPngChunks(
        [&](size_t off, unsigned char* buf, size_t len) {
          std::memcpy(buf, data + off, len);
          return true;
        },
        ref.bytes.size(), name);
    in = OIIO::ImageInput::open("embedded." + ext, nullptr, &mem);
  } else {
    std::error_code ec;
    if (!std::filesystem::exists(ref.path, ec)) throw InputError(fileMessage(ref.path, "texture file not found"));
    checkPngFile(ref.path);
    in = OIIO::ImageInput::open(ref.path);
  }
  if (!in) throw InputError(fileMessage(name, "cannot read texture: " + OIIO::geterror()));
  const bool srgb = isEncodedInteger(in->spec());
  Image raw = readWith(std::move(in), name);
  return toLinearRgb(raw, srgb);
}

namespace {

// An ImageInput on a texture reference (file or embedded bytes), its PNG chunks checked first.
struct OpenTexture {
  std::unique_ptr<OIIO::Filesystem::IOMemReader> mem;
  std::unique_ptr<OIIO::ImageInput> in;
  std::string name;
};

OpenTexture openTexture(const TextureRef& ref, const std::string& context) {
  OpenTexture t;
  t.name = ref.path.empty() ? context + " (embedded texture)" : ref.path;
  if (!ref.bytes.empty()) {
    std::string ext = ref.mime == "image/jpeg" ? "jpg" : ref.mime == "image/png" ? "png" : "";
    if (ext.empty()) ext = ref.bytes.size() > 3 && ref.bytes[0] == 0xFF && ref.bytes[1] == 0xD8 ? "jpg" : "png";
    const auto* data = ref.bytes.data();
    checkPngChunks(
        [&](size_t off, unsigned char* buf, size_t len) {
          std::memcpy(buf, data + off, len);
          return true;
        },
        ref.bytes.size(), t.name);
    t.mem = std::make_unique<OIIO::Filesystem::IOMemReader>(ref.bytes.data(), ref.bytes.size());
    t.in = OIIO::ImageInput::open("embedded." + ext, nullptr, t.mem.get());
  } else {
    std::error_code ec;
    if (!std::filesystem::exists(ref.path, ec)) throw InputError(fileMessage(ref.path, "texture file not found"));
    checkPngFile(ref.path);
    t.in = OIIO::ImageInput::open(ref.path);
  }
  if (!t.in) throw InputError(fileMessage(t.name, "cannot read texture: " + OIIO::geterror()));
  const OIIO::ImageSpec& spec = t.in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) throw InputError(fileMessage(t.name, "image has no pixels"));
  if (spec.depth > 1) throw InputError(fileMessage(t.name, "volume images are not supported"));
  return t;
}

}  // namespace

TextureImage readTextureImage(const TextureRef& ref, const std::string& context, bool flip_v) {
  OpenTexture t = openTexture(ref, context);
  const OIIO::ImageSpec spec = t.in->spec();
  if (spec.format.basetype != OIIO::TypeDesc::UINT8) {
    t.in->close();
    Image img = readColorTexture(ref, context);
    if (flip_v)
      for (int y = 0; y < img.height / 2; ++y)
        std::swap_ranges(img.at(0, y), img.at(0, y) + size_t(img.width) * 3, img.at(0, img.height - 1 - y));
    return TextureImage::fromLinear(img);
  }
  checkMemory(t.name, "the " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + " texture",
              TextureImage::estimateBytes(spec.width, spec.height, true) +
                  double(spec.width) * double(spec.height) * double(spec.nchannels));
  const int nc = spec.nchannels;
  std::vector<std::uint8_t> raw(size_t(spec.width) * size_t(spec.height) * size_t(nc));
  if (!t.in->read_image(0, 0, 0, nc, OIIO::TypeDesc::UINT8, raw.data()))
    throw InputError(fileMessage(t.name, "cannot decode image: " + t.in->geterror()));
  t.in->close();
  std::vector<std::uint8_t> rgb(size_t(spec.width) * size_t(spec.height) * 3);
  for (int y = 0; y < spec.height; ++y) {
    const size_t src_row = size_t(flip_v ? spec.height - 1 - y : y);
    for (int x = 0; x < spec.width; ++x)
      for (int c = 0; c < 3; ++c)
        rgb[(size_t(y) * size_t(spec.width) + size_t(x)) * 3 + size_t(c)] =
            raw[(src_row * size_t(spec.width) + size_t(x)) * size_t(nc) + size_t(nc >= 3 ? c : 0)];  // grey (+ alpha) replicated
  }
  return TextureImage::fromSrgb8(spec.width, spec.height, std::move(rgb));
}

namespace {

struct WantedImage {
  size_t material;
  int tile;
  TextureRef ref;
};

std::vector<WantedImage> wantedImages(const std::vector<Material>& materials, const std::vector<std::set<int>>& used) {
  std::vector<WantedImage> wants;
  for (size_t m = 0; m < materials.size() && m < used.size(); ++m)
    for (int tile : used[m]) {
      TextureRef ref = materials[m].base_color;
      if (materials[m].udim) ref.path = udimTilePath(ref.path, tile);
      wants.push_back({m, tile, ref});
    }
  return wants;
}

}  // namespace

PerImage<std::pair<int, int>> textureSizes(const std::vector<Material>& materials, const std::vector<std::set<int>>& used,
                                           const std::string& context) {
  PerImage<std::pair<int, int>> sizes(materials.size());
  for (const auto& w : wantedImages(materials, used)) {
    OpenTexture t = openTexture(w.ref, context);
    sizes[w.material][w.tile] = {t.in->spec().width, t.in->spec().height};
  }
  return sizes;
}

std::shared_ptr<const TextureSet> loadTextureSet(const std::vector<Material>& materials, const std::vector<int>& face_material,
                                                 const std::vector<std::set<int>>& used, const std::string& context,
                                                 const PerImage<int>* finest) {
  auto S = std::make_shared<TextureSet>();
  S->materials = materials;
  S->face_material = face_material;
  S->images.resize(materials.size());
  // Every image the faces use, each file once; the total checked before decoding any.
  const std::vector<WantedImage> wants = wantedImages(materials, used);
  auto firstLevel = [&](const WantedImage& w) {
    if (!finest || w.material >= finest->size()) return 0;
    const auto it = (*finest)[w.material].find(w.tile);
    return it == (*finest)[w.material].end() ? 0 : std::max(0, it->second);
  };
  double total = 0;
  for (const auto& w : wants) {
    OpenTexture t = openTexture(w.ref, context);
    const auto& spec = t.in->spec();
    total += TextureImage::estimateBytes(spec.width, spec.height, spec.format.basetype == OIIO::TypeDesc::UINT8) /
             std::pow(4.0, firstLevel(w));
  }
  checkMemory(context, std::to_string(wants.size()) + " texture images", total);
  // Each file once, kept down to the finest level any of its users samples.
  auto keyOf = [](const WantedImage& w) { return w.ref.path.empty() ? "embedded:" + std::to_string(w.material) : w.ref.path; };
  std::map<std::string, int> level;
  for (const auto& w : wants) {
    auto [it, added] = level.emplace(keyOf(w), firstLevel(w));
    if (!added) it->second = std::min(it->second, firstLevel(w));
  }
  std::map<std::string, std::shared_ptr<const TextureImage>> by_file;
  for (const auto& w : wants) {
    const std::string key = keyOf(w);
    auto it = by_file.find(key);
    if (it == by_file.end()) {
      TextureImage img = readTextureImage(w.ref, context);
      img.dropFinerThan(level[key]);
      it = by_file.emplace(key, std::make_shared<const TextureImage>(std::move(img))).first;
    }
    S->images[w.material][w.tile] = it->second;
  }
  return S;
}

Image readImageRaw(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(fileMessage(path, "no such file"));
  checkPngFile(path);
  return readWith(OIIO::ImageInput::open(path), path);
}

namespace {

// Opens `out` on name (with an optional in-memory proxy) and writes img in the encoding.
void encodeTo(const std::string& name, OIIO::Filesystem::IOProxy* proxy, const Image& img, ImageEncoding enc,
              const std::string& what) {
  const bool exr = enc == ImageEncoding::ExrFloat;
  const bool sixteen = enc == ImageEncoding::Png16Linear;
  const OIIO::TypeDesc type = exr ? OIIO::TypeDesc::FLOAT : sixteen ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
  OIIO::ImageSpec spec(img.width, img.height, img.channels, type);
  if (enc == ImageEncoding::Png8Srgb) spec.attribute("oiio:ColorSpace", "sRGB");
  else if (!exr) spec.attribute("oiio:ColorSpace", "Linear");
  if (!exr) spec.attribute("png:compressionLevel", 1);  // measured: level 1 writes 4096^2 3x faster than 6
  if (exr) spec.attribute("compression", "zip");
  // OpenImageIO stamps EXR files with the time of writing unless DateTime is set: a fixed
  // stamp keeps the same input's output byte-identical (the value is the Unix epoch).
  if (exr) spec.attribute("DateTime", "1970:01:01 00:00:00");
  auto out = OIIO::ImageOutput::create(exr ? "openexr" : "png");
  if (out && proxy) out->set_ioproxy(proxy);
  if (!out || !out->open(name, spec))
    throw InputError(fileMessage(what, "cannot write image: " + (out ? out->geterror() : OIIO::geterror())));
  bool ok;
  const size_t n = img.pixels.size();
  if (exr) ok = out->write_image(OIIO::TypeDesc::FLOAT, img.pixels.data());
  else if (sixteen) {
    std::vector<uint16_t> px(n);
    for (size_t i = 0; i < n; ++i) px[i] = uint16_t(std::lround(std::clamp(img.pixels[i], 0.f, 1.f) * 65535.f));
    ok = out->write_image(OIIO::TypeDesc::UINT16, px.data());
  } else {
    // 8-bit through a 4096-entry table (the sRGB curve is smooth enough that the table
    // picks the same byte as the exact formula except at a few rounding ties).
    static const auto table = [] {
      std::array<std::array<uint8_t, 4097>, 2> t{};
      for (int i = 0; i <= 4096; ++i) {
        const float v = float(i) / 4096.f;
        t[0][size_t(i)] = uint8_t(std::lround(v * 255.f));
        t[1][size_t(i)] = uint8_t(std::lround(linearToSrgb(v) * 255.f));
      }
      return t;
    }();
    const auto& lut = table[enc == ImageEncoding::Png8Srgb ? 1 : 0];
    std::vector<uint8_t> px(n);
    for (size_t i = 0; i < n; ++i) px[i] = lut[size_t(std::lround(std::clamp(img.pixels[i], 0.f, 1.f) * 4096.f))];
    ok = out->write_image(OIIO::TypeDesc::UINT8, px.data());
  }
  if (!ok || !out->close()) throw InputError(fileMessage(what, "cannot write image: " + out->geterror()));
}

}  // namespace

void writeImage(const std::string& path, const Image& img, ImageEncoding enc) {
  writeAtomically(path, [&](const std::string& tmp) { encodeTo(tmp, nullptr, img, enc, path); });
}

std::vector<unsigned char> encodePng(const Image& img, ImageEncoding enc) {
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput vec(bytes);
  encodeTo("memory.png", &vec, img, enc, "in-memory PNG");
  return bytes;
}

ImageComparison compareImages(const std::string& a, const std::string& b, double threshold, const std::string& diff_png) {
  OIIO::ImageBuf A(a), B(b);
  for (auto* buf : {&A, &B})
    if (!buf->init_spec(buf->name(), 0, 0) || !buf->read(0, 0, true, OIIO::TypeDesc::FLOAT))
      throw InputError(fileMessage(buf->name(), "cannot read image: " + buf->geterror()));
  if (A.spec().width != B.spec().width || A.spec().height != B.spec().height || A.spec().nchannels != B.spec().nchannels)
    throw InputError(fileMessage(b, "image size or channels differ from " + a + " (" + std::to_string(A.spec().width) + "x" +
                                        std::to_string(A.spec().height) + "x" + std::to_string(A.spec().nchannels) + " vs " +
                                        std::to_string(B.spec().width) + "x" + std::to_string(B.spec().height) + "x" +
                                        std::to_string(B.spec().nchannels) + ")"));
  const auto r = OIIO::ImageBufAlgo::compare(A, B, float(threshold), float(threshold));
  ImageComparison c;
  c.mean_error = r.meanerror;
  c.rms_error = r.rms_error;
  c.max_error = r.maxerror;
  c.psnr = r.PSNR;
  c.pixels_over = long(r.nfail);
  c.pixels = long(A.spec().width) * A.spec().height;
  c.max_x = r.maxx;
  c.max_y = r.maxy;
  if (!diff_png.empty()) {
    OIIO::ImageBuf D = OIIO::ImageBufAlgo::absdiff(A, B);
    const float scale = c.max_error > 0 ? float(1.0 / c.max_error) : 1.f;
    D = OIIO::ImageBufAlgo::mul(D, scale);
    Image img(D.spec().width, D.spec().height, D.spec().nchannels);
    D.get_pixels(D.roi(), OIIO::TypeDesc::FLOAT, img.pixels.data());
    writeImage(diff_png, img, ImageEncoding::Png8Linear);
  }
  return c;
}

}  // namespace slitmap
