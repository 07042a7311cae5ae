// A text as a QR code in a PNG file (libqrencode for the symbol, libpng's simplified
// write API for the file), black modules on white, for a sticker on the gateway.
#pragma once

#include <filesystem>
#include <string>

namespace physiod::cli {

struct QrPngOptions {
  // ISO/IEC 18004:2015 section 9.1: the symbol needs a light margin of 4 modules on every
  // side to be found by a reader.
  int quiet_zone_modules = 4;
  int module_px = 8;  // a module 8 pixels square: about 1 mm printed at 200 dpi
};

struct QrPngResult {
  bool ok = false;
  int modules = 0;      // the symbol's width in modules, without the quiet zone
  int width_px = 0;     // the image's width and height
  std::string message;  // why not, when not ok
};

// Error correction level M (15 % of the codewords recoverable: a scuffed sticker still reads).
QrPngResult write_qr_png(const std::string& text, const std::filesystem::path& file, const QrPngOptions& options = {});

}  // namespace physiod::cli
