// QR code PNG writer (see qr_png.h).
#include "daemon/cli/qr_png.h"

#include <png.h>
#include <qrencode.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <vector>

namespace physiod::cli {
namespace {

constexpr unsigned char kDark = 0;     // 8-bit grey: black
constexpr unsigned char kLight = 255;  // white
constexpr unsigned char kModuleIsDark = 0x01;  // libqrencode: bit 0 of a module's byte (qrencode.h, QRcode)
// libqrencode: version 0 = the smallest symbol that holds the text.
constexpr int kSmallestVersion = 0;

struct QrFree {
  void operator()(QRcode* q) const { QRcode_free(q); }
};

}  // namespace

QrPngResult write_qr_png(const std::string& text, const std::filesystem::path& file, const QrPngOptions& options) {
  // Byte mode, case-sensitive: a URL's lower-case letters stay as they are.
  const std::unique_ptr<QRcode, QrFree> qr(
      QRcode_encodeString(text.c_str(), kSmallestVersion, QR_ECLEVEL_M, QR_MODE_8, 1));
  if (!qr) return {false, 0, 0, std::string("cannot encode the text as a QR code: ") + std::strerror(errno)};
  const int modules = qr->width;
  const int side = modules + 2 * options.quiet_zone_modules;
  const int width_px = side * options.module_px;
  std::vector<unsigned char> pixels(static_cast<std::size_t>(width_px) * static_cast<std::size_t>(width_px), kLight);
  for (int y = 0; y < modules; ++y) {
    for (int x = 0; x < modules; ++x) {
      if (!(qr->data[y * modules + x] & kModuleIsDark)) continue;
      const int px0 = (x + options.quiet_zone_modules) * options.module_px;
      const int py0 = (y + options.quiet_zone_modules) * options.module_px;
      for (int py = py0; py < py0 + options.module_px; ++py)
        std::memset(&pixels[static_cast<std::size_t>(py) * static_cast<std::size_t>(width_px) + px0], kDark,
                    static_cast<std::size_t>(options.module_px));
    }
  }
  png_image image;
  std::memset(&image, 0, sizeof image);  // png.h: the whole structure zeroed, then described
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width_px);
  image.height = static_cast<png_uint_32>(width_px);
  image.format = PNG_FORMAT_GRAY;
  if (!png_image_write_to_file(&image, file.c_str(), 0, pixels.data(), width_px, nullptr)) {
    std::string why = image.message;
    png_image_free(&image);
    return {false, modules, width_px, "cannot write " + file.string() + ": " + why};
  }
  return {true, modules, width_px, {}};
}

}  // namespace physiod::cli
