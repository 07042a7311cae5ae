// Zip archives and minimal xlsx packages for tests, written with libzip.
#include "tests/support/zip_writer.h"

#include <zip.h>

#include <stdexcept>

namespace physiod::test {

void write_zip(const std::filesystem::path& path, const ZipEntries& entries) {
  int error = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  if (!z) throw std::runtime_error("zip_open failed for " + path.string());
  for (const auto& [name, content] : entries) {
    // The buffers stay alive until zip_close (entries outlives it).
    zip_source_t* s = zip_source_buffer(z, content.data(), content.size(), 0);
    if (!s || zip_file_add(z, name.c_str(), s, ZIP_FL_OVERWRITE | ZIP_FL_ENC_UTF_8) < 0) {
      if (s) zip_source_free(s);
      const std::string m = zip_strerror(z);
      zip_discard(z);
      throw std::runtime_error("zip_file_add " + name + ": " + m);
    }
  }
  if (zip_close(z) != 0) {
    const std::string m = zip_strerror(z);
    zip_discard(z);
    throw std::runtime_error("zip_close " + path.string() + ": " + m);
  }
}

void write_xlsx(const std::filesystem::path& path, const std::string& sheet_xml, const std::string& shared_strings_xml,
                const std::string& styles_xml, const ZipEntries& extra) {
  const std::string ct = "http://schemas.openxmlformats.org/officeDocument/2006/relationships/";
  std::string types =
      "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"yes\"?>\n"
      "<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">"
      "<Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>"
      "<Default Extension=\"xml\" ContentType=\"application/xml\"/>"
      "<Override PartName=\"/xl/workbook.xml\" "
      "ContentType=\"application/vnd.openxmlformats-officedocument.spreadsheetml.sheet.main+xml\"/>"
      "<Override PartName=\"/xl/worksheets/sheet1.xml\" "
      "ContentType=\"application/vnd.openxmlformats-officedocument.spreadsheetml.worksheet+xml\"/>"
      "</Types>";
  std::string rels =
      "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"yes\"?>\n"
      "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">"
      "<Relationship Id=\"rId1\" Type=\"" +
      ct + "officeDocument\" Target=\"xl/workbook.xml\"/></Relationships>";
  std::string workbook =
      "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"yes\"?>\n"
      "<workbook xmlns=\"" +
      std::string(kSpreadsheetNs) + "\" xmlns:r=\"" + ct.substr(0, ct.size() - 1) +
      "\">"
      "<sheets><sheet name=\"Sheet1\" sheetId=\"1\" r:id=\"rId1\"/></sheets></workbook>";
  std::string workbook_rels =
      "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"yes\"?>\n"
      "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">"
      "<Relationship Id=\"rId1\" Type=\"" +
      ct + "worksheet\" Target=\"worksheets/sheet1.xml\"/>";
  if (!shared_strings_xml.empty())
    workbook_rels += "<Relationship Id=\"rId2\" Type=\"" + ct + "sharedStrings\" Target=\"sharedStrings.xml\"/>";
  if (!styles_xml.empty())
    workbook_rels += "<Relationship Id=\"rId3\" Type=\"" + ct + "styles\" Target=\"styles.xml\"/>";
  workbook_rels += "</Relationships>";
  ZipEntries entries = {{"[Content_Types].xml", types},
                        {"_rels/.rels", rels},
                        {"xl/workbook.xml", workbook},
                        {"xl/_rels/workbook.xml.rels", workbook_rels},
                        {"xl/worksheets/sheet1.xml", sheet_xml}};
  if (!shared_strings_xml.empty()) entries.push_back({"xl/sharedStrings.xml", shared_strings_xml});
  if (!styles_xml.empty()) entries.push_back({"xl/styles.xml", styles_xml});
  for (const auto& e : extra) entries.push_back(e);
  write_zip(path, entries);
}

}  // namespace physiod::test
