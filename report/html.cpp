#include "report/html.h"
#include "core/common/text.h"
#include "core/common/version.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include <ft2build.h>
#include <CLI/Version.hpp>
#include <Eigen/Core>
#include FT_FREETYPE_H
#include <oneapi/dnnl/dnnl.h>
#include <openssl/opensslv.h>
#include <png.h>
#include <zlib.h>
#include <opencv2/core/version.hpp>

#include "report/report_css.h"

namespace lm::html {

std::string escape(std::string_view text) {
    return escape_markup(text, Markup::html);
}

std::string number(double value) {
    if (std::isnan(value)) return "NaN";
    if (std::isinf(value)) return value > 0 ? "∞" : "−∞";
    char buffer[64];
    if (value == std::floor(value) && std::fabs(value) < 1e12) {
        std::snprintf(buffer, sizeof buffer, "%.0f", value);
    } else {
        std::snprintf(buffer, sizeof buffer, "%.4g", value);
    }
    std::string text = buffer;
    if (text == "-0") text = "0";
    return text;
}

std::string value_text(const nlohmann::json& value) {
    if (value.is_null()) return "—";
    if (value.is_boolean()) return value.get<bool>() ? "yes" : "no";
    if (value.is_number()) return number(value.get<double>());
    if (value.is_string()) return value.get<std::string>();
    return value.dump();
}

std::optional<PixelSize> png_size(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    unsigned char header[24];
    if (!in.read(reinterpret_cast<char*>(header), sizeof header)) return std::nullopt;
    static const unsigned char k_signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    for (int i = 0; i < 8; ++i)
        if (header[i] != k_signature[i]) return std::nullopt;
    if (header[12] != 'I' || header[13] != 'H' || header[14] != 'D' || header[15] != 'R')
        return std::nullopt;
    auto be32 = [&](int at) {
        return int(header[at]) << 24 | int(header[at + 1]) << 16 | int(header[at + 2]) << 8 |
               int(header[at + 3]);
    };
    return PixelSize{be32(16), be32(20)};
}

const char* stylesheet() {
    return k_report_css;
}

std::string page_begin(const std::string& title) {
    std::string out;
    out += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
    out += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
    out += "<meta name=\"color-scheme\" content=\"light dark\">\n";
    out += "<title>" + escape(title) + "</title>\n<style>\n";
    out += k_report_css;
    out += "\n</style>\n</head>\n<body>\n<main>\n";
    return out;
}

std::string page_end(const std::string& footer_html) {
    return "<footer>" + footer_html + "</footer>\n</main>\n</body>\n</html>\n";
}

Cell text_cell(const std::string& text) {
    return Cell{text, false, false, ""};
}
Cell num_cell(double value) {
    return Cell{number(value), true, false, ""};
}
Cell json_cell(const nlohmann::json& value) {
    return Cell{value_text(value), value.is_number(), false, ""};
}
Cell raw_cell(const std::string& html, bool numeric) {
    return Cell{html, numeric, true, ""};
}

std::string table(const std::vector<std::string>& header,
                  const std::vector<std::vector<Cell>>& rows, const std::string& caption,
                  bool align_numbers) {
    std::string out = "<div class=\"table-wrap\"><table>\n";
    if (!caption.empty()) out += "<caption>" + escape(caption) + "</caption>\n";
    // A column is numeric (right-aligned header) when every non-empty cell in it is.
    std::vector<bool> numeric(header.size(), !rows.empty() && align_numbers);
    for (const auto& row : rows)
        for (size_t c = 0; c < row.size() && c < header.size(); ++c)
            if (!row[c].numeric && row[c].content != "—") numeric[c] = false;
    out += "<thead><tr>";
    for (size_t c = 0; c < header.size(); ++c)
        out +=
            std::string(numeric[c] ? "<th class=\"num\">" : "<th>") + escape(header[c]) + "</th>";
    out += "</tr></thead>\n<tbody>\n";
    for (const auto& row : rows) {
        out += "<tr>";
        for (size_t c = 0; c < row.size(); ++c) {
            const Cell& cell = row[c];
            const bool dash_in_numbers = cell.content == "—" && c < numeric.size() && numeric[c];
            std::string cls = (cell.numeric && align_numbers) || dash_in_numbers ? "num" : "";
            if (!cell.css_class.empty()) cls += (cls.empty() ? "" : " ") + cell.css_class;
            out += cls.empty() ? "<td>" : "<td class=\"" + cls + "\">";
            out += cell.raw ? cell.content : escape(cell.content);
            out += "</td>";
        }
        out += "</tr>\n";
    }
    out += "</tbody></table></div>\n";
    return out;
}

std::string figure(const std::string& src, const std::string& alt, const std::string& caption_html,
                   std::optional<PixelSize> size, const std::string& css_class) {
    std::string out = css_class.empty() ? "<figure>" : "<figure class=\"" + css_class + "\">";
    out += "<img src=\"" + escape(src) + "\" alt=\"" + escape(alt) + "\"";
    if (size)
        out += " width=\"" + std::to_string(size->width) + "\" height=\"" +
               std::to_string(size->height) + "\"";
    out += "><figcaption>" + caption_html + "</figcaption></figure>\n";
    return out;
}

nlohmann::json library_versions() {
    nlohmann::json v;
    v["latentmap"] = lm::program_version();
    v["revision"] = lm::source_revision();
    v["eigen"] = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
                 "." + std::to_string(EIGEN_MINOR_VERSION);
    v["opencv"] = CV_VERSION;
    const dnnl_version_t* dnnl = dnnl_version();
    v["onednn"] = std::to_string(dnnl->major) + "." + std::to_string(dnnl->minor) + "." +
                  std::to_string(dnnl->patch);
    v["libpng"] = PNG_LIBPNG_VER_STRING;
    v["freetype"] = std::to_string(FREETYPE_MAJOR) + "." + std::to_string(FREETYPE_MINOR) + "." +
                    std::to_string(FREETYPE_PATCH);
    v["zlib"] = ZLIB_VERSION;
    v["openssl"] = OPENSSL_VERSION_TEXT;
    v["nlohmann_json"] = std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                         std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                         std::to_string(NLOHMANN_JSON_VERSION_PATCH);
    v["cli11"] = CLI11_VERSION;
    v["compiler"] = __VERSION__;
    return v;
}

}  // namespace lm::html
