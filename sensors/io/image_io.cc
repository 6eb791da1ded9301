#include "sensors/io/image_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>
#include <vector>

#include "sensors/atomic_file.h"
#include "sensors/input_error.h"
#include "sensors/io/jpeg_decoder.h"
#include "sensors/io/jpeg_encoder.h"
#include "sensors/io/png_codec.h"

namespace tofslam {

namespace {

constexpr std::uintmax_t kMaxImageFileBytes = 512u << 20;
constexpr int kJpegQuality = 95;  // what cv::imwrite wrote

// One open, fstat and read of the announced size (a file that grew is read to its end); the
// std::filesystem + ifstream version took two stats and a stream: 10-30 us a file against 7.
std::vector<unsigned char> ReadBytes(const std::string& path) {
  struct Fd {
    int fd;
    ~Fd() {
      if (fd >= 0) ::close(fd);
    }
  } f{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK)};  // a FIFO must not block the open
  if (f.fd < 0) throw InputError(path, 0, "image file is missing or unreadable");
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) throw InputError(path, 0, "image file is unreadable");
  if (S_ISDIR(st.st_mode)) throw InputError(path, 0, "is a directory, expected an image file");
  if (!S_ISREG(st.st_mode)) throw InputError(path, 0, "is not a regular file (a pipe or device?)");
  const std::uintmax_t size = st.st_size > 0 ? static_cast<std::uintmax_t>(st.st_size) : 0;
  if (size > kMaxImageFileBytes) {
    throw InputError(path, 0,
                     "image file is " + std::to_string(size >> 20) + " MB, more than " +
                         std::to_string(kMaxImageFileBytes >> 20) + " MB");
  }
  std::vector<unsigned char> bytes(static_cast<size_t>(size) + 1);  // + 1: sees the end at once
  size_t used = 0;
  while (true) {
    if (used == bytes.size()) {
      if (bytes.size() > kMaxImageFileBytes) throw InputError(path, 0, "image file keeps growing");
      bytes.resize(bytes.size() * 2);
    }
    const ssize_t n = ::read(f.fd, bytes.data() + used, bytes.size() - used);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(path, 0, "image file is unreadable");
    if (n == 0) break;
    used += static_cast<size_t>(n);
  }
  bytes.resize(used);
  return bytes;
}

bool IsPng(const std::vector<unsigned char>& b) {
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return b.size() >= 8 && std::memcmp(b.data(), kSig, 8) == 0;
}
bool IsJpeg(const std::vector<unsigned char>& b) {
  return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF;
}

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}

// Walks the JPEG markers up to the first start-of-frame (SOF0..SOF15 except DHT, JPG, DAC).
ImageHeader ParseJpegHeader(const unsigned char* d, size_t n) {
  ImageHeader h;
  size_t i = 2;
  while (i + 4 <= n) {
    if (d[i] != 0xFF) {
      h.error = "JPEG marker expected";
      return h;
    }
    const unsigned char m = d[i + 1];
    if (m == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    const size_t len = (size_t{d[i + 2]} << 8) | d[i + 3];
    if (len < 2) {
      h.error = "JPEG segment length below 2";
      return h;
    }
    if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
      if (len < 7 || i + 2 + 7 > n) break;
      h.height = (d[i + 5] << 8) | d[i + 6];
      h.width = (d[i + 7] << 8) | d[i + 8];
      h.ok = h.width > 0 && h.height > 0;
      if (!h.ok) h.error = "JPEG frame has a zero side";
      return h;
    }
    i += 2 + len;
  }
  h.error = "no JPEG start-of-frame marker";
  return h;
}

void CheckHeader(const std::string& path, const std::vector<unsigned char>& bytes, int w, int h);

// libpng and libjpeg accept some truncated files and return garbage rows: check the end first.
void CheckJpegComplete(const std::string& path, const std::vector<unsigned char>& bytes) {
  size_t end = bytes.size();
  while (end > 2 && (bytes[end - 1] == 0 || bytes[end - 1] == '\n')) --end;  // padding
  if (end < 4 || bytes[end - 2] != 0xFF || bytes[end - 1] != 0xD9) {
    throw InputError(path, 0, "truncated JPEG (no end-of-image marker)");
  }
}

// Checks that the file is a PNG or JPEG, complete, and that its header announces a plausible size.
void CheckImageFile(const std::string& path, const std::vector<unsigned char>& bytes,
                    int expected_w, int expected_h) {
  if (bytes.empty()) throw InputError(path, 0, "image file is empty");
  CheckHeader(path, bytes, expected_w, expected_h);
  if (IsPng(bytes)) {
    // A complete PNG ends with the IEND chunk: 4-byte length 0, "IEND", 4-byte CRC.
    if (bytes.size() < 20 || std::memcmp(&bytes[bytes.size() - 8], "IEND", 4) != 0) {
      throw InputError(path, 0, "truncated PNG (no IEND chunk at the end)");
    }
  } else if (IsJpeg(bytes)) {
    CheckJpegComplete(path, bytes);
  } else {
    throw InputError(path, 0, "not a PNG or JPEG file");
  }
}

// Decodes a PNG after the checks of CheckImageFile.
DecodedPng DecodePngFile(const std::string& path, const std::vector<unsigned char>& bytes,
                         PngDecode mode, int expected_w, int expected_h) {
  CheckImageFile(path, bytes, expected_w, expected_h);
  DecodedPng img;
  std::string error;
  if (!DecodePng(bytes.data(), bytes.size(), mode, &img, &error)) {
    throw InputError(path, 0, "corrupt image: " + error);
  }
  return img;
}

std::string SizeMismatch(int cols, int rows, int w, int h) {
  return "image is " + std::to_string(cols) + "x" + std::to_string(rows) + ", expected " +
         std::to_string(w) + "x" + std::to_string(h);
}

void CheckHeader(const std::string& path, const std::vector<unsigned char>& bytes, int w, int h) {
  const ImageHeader header = ParseImageHeader(bytes.data(), bytes.size());
  if (!header.ok) throw InputError(path, 0, header.error);
  if (header.width > kMaxImageSidePx || header.height > kMaxImageSidePx) {
    throw InputError(path, 0,
                     "image header says " + std::to_string(header.width) + "x" +
                         std::to_string(header.height) + ", more than " +
                         std::to_string(kMaxImageSidePx) + " px on a side");
  }
  if ((w > 0 && header.width != w) || (h > 0 && header.height != h)) {
    throw InputError(path, 0, SizeMismatch(header.width, header.height, w, h));
  }
}

void CheckSize(const std::string& path, int cols, int rows, int w, int h) {
  if ((w > 0 && cols != w) || (h > 0 && rows != h)) {
    throw InputError(path, 0, SizeMismatch(cols, rows, w, h));
  }
}

// A grey PNG's samples as 16-bit values (8-bit values kept as they are).
ImageU16 ToU16(DecodedPng img) {
  ImageU16 out(img.width, img.height);
  if (img.bit_depth == 16) {
    out.data = std::move(img.pixels16);
  } else {
    std::copy(img.pixels8.begin(), img.pixels8.end(), out.data.begin());
  }
  return out;
}

void WriteBytesAtomic(const std::string& path, const std::vector<unsigned char>& bytes) {
  WriteFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

bool HasJpegExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg";
}

}  // namespace

ImageHeader ParseImageHeader(const unsigned char* data, size_t size) {
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  ImageHeader h;
  if (size >= 8 && std::memcmp(data, kSig, 8) == 0) {
    // The first chunk must be IHDR: length 13, "IHDR", width, height (big endian).
    if (size < 24 || BigEndian32(data + 8) != 13 || std::memcmp(data + 12, "IHDR", 4) != 0) {
      h.error = "PNG without an IHDR chunk first";
      return h;
    }
    const uint32_t w = BigEndian32(data + 16), ht = BigEndian32(data + 20);
    if (w == 0 || ht == 0 || w > 0x7fffffffu || ht > 0x7fffffffu) {
      h.error = "PNG header has an invalid size " + std::to_string(w) + "x" + std::to_string(ht);
      return h;
    }
    h.width = static_cast<int>(w);
    h.height = static_cast<int>(ht);
    h.ok = true;
    return h;
  }
  if (size >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF) {
    return ParseJpegHeader(data, size);
  }
  h.error = "not a PNG or JPEG file";
  return h;
}

ImageU16 ReadDepthPng(const std::string& path, int expected_width, int expected_height) {
  const std::vector<unsigned char> bytes = ReadBytes(path);
  if (IsJpeg(bytes)) throw InputError(path, 0, "depth image must be a 16-bit PNG, found a JPEG");
  DecodedPng img =
      DecodePngFile(path, bytes, PngDecode::kAsStored, expected_width, expected_height);
  if (img.channels != 1 || img.bit_depth != 16) {
    throw InputError(path, 0,
                     "depth image must be 16-bit single-channel, found " +
                         std::to_string(img.bit_depth) + "-bit with " +
                         std::to_string(img.channels) + " channel(s)");
  }
  CheckSize(path, img.width, img.height, expected_width, expected_height);
  return ToU16(std::move(img));
}

ImageU16 ReadGrayImage(const std::string& path, int expected_width, int expected_height) {
  const std::vector<unsigned char> bytes = ReadBytes(path);
  if (IsJpeg(bytes)) {
    CheckImageFile(path, bytes, expected_width, expected_height);
    ImageU16 out = DecodeJpegGray(path, bytes.data(), bytes.size());
    CheckSize(path, out.width, out.height, expected_width, expected_height);
    return out;
  }
  DecodedPng img =
      DecodePngFile(path, bytes, PngDecode::kAsStored, expected_width, expected_height);
  if (img.channels != 1) {
    throw InputError(path, 0, "amplitude image must be 8- or 16-bit single-channel");
  }
  CheckSize(path, img.width, img.height, expected_width, expected_height);
  return ToU16(std::move(img));
}

ImageRgb8 ReadColorImage(const std::string& path, int expected_width, int expected_height) {
  const std::vector<unsigned char> bytes = ReadBytes(path);
  if (IsJpeg(bytes)) {  // libjpeg straight to RGB (sensors/io/jpeg_decoder.h)
    CheckImageFile(path, bytes, expected_width, expected_height);
    ImageRgb8 out = DecodeJpegRgb(path, bytes.data(), bytes.size());
    CheckSize(path, out.width, out.height, expected_width, expected_height);
    return out;
  }
  DecodedPng img = DecodePngFile(path, bytes, PngDecode::kRgb8, expected_width, expected_height);
  CheckSize(path, img.width, img.height, expected_width, expected_height);
  ImageRgb8 out;
  out.width = img.width;
  out.height = img.height;
  out.data = std::move(img.pixels8);
  return out;
}

void WritePng16(const std::string& path, const ImageU16& image) {
  WriteBytesAtomic(path, EncodePng(image.data.data(), image.width, image.height, 1, 16));
}

void WriteGray8Png(const std::string& path, const ImageU16& image) {
  std::vector<uint8_t> gray(image.data.size());
  for (size_t i = 0; i < gray.size(); ++i) {
    gray[i] = static_cast<uint8_t>(std::min<uint16_t>(image.data[i], 255));  // saturates at 255
  }
  WriteBytesAtomic(path, EncodePng(gray.data(), image.width, image.height, 1, 8));
}

void WriteColorImage(const std::string& path, const ImageRgb8& image) {
  WriteBytesAtomic(path, HasJpegExtension(path)
                             ? EncodeJpeg(image.data.data(), image.width, image.height,
                                          JpegPixels::kRgb, kJpegQuality)
                             : EncodePng(image.data.data(), image.width, image.height, 3, 8));
}

}  // namespace tofslam
