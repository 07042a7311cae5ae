// Writing zip archives and minimal xlsx packages for tests (libzip): the xlsx reader's
// cases (inline strings, day fractions, sparse cells, damaged parts) need workbooks that
// no real export has.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace physiod::test {

using ZipEntries = std::vector<std::pair<std::string, std::string>>;  // name, content

// A zip archive (deflated entries) at `path`; throws std::runtime_error on failure.
void write_zip(const std::filesystem::path& path, const ZipEntries& entries);

// An xlsx package of one worksheet "Sheet1" (ECMA-376: content types, package and
// workbook relationships, the workbook) around the parts given; the shared strings and
// styles parts are left out when empty. `extra` entries are added as they are.
void write_xlsx(const std::filesystem::path& path, const std::string& sheet_xml,
                const std::string& shared_strings_xml = {}, const std::string& styles_xml = {},
                const ZipEntries& extra = {});

// The SpreadsheetML namespace, for the parts' root elements.
inline constexpr const char* kSpreadsheetNs = "http://schemas.openxmlformats.org/spreadsheetml/2006/main";

}  // namespace physiod::test
