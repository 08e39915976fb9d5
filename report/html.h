// Small HTML building blocks shared by the report and the comparison: escaping, number
// formatting (the one formatter every table uses, so tests can compare strings), tables
// with right-aligned numeric cells, figures with captions, base64 data URIs, the embedded
// stylesheet (assets/css/report.css, compiled in) and library versions for run cards.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/text.h"

namespace lm::html {

std::string escape(std::string_view text);

// Integers as integers; otherwise 4 significant digits ("0.08", "1.37", "5235", "1.2e-05").
std::string number(double value);
// null -> "—", bool -> yes/no, number -> number(), string -> itself, else compact JSON.
std::string value_text(const nlohmann::json& value);

using lm::base64;  // core/common/text.h

// Width and height from a PNG's IHDR chunk, or nullopt when the file is not a PNG.
struct PixelSize {
    int width = 0, height = 0;
};
std::optional<PixelSize> png_size(const std::filesystem::path& file);

// The stylesheet, compiled in from assets/css/report.css.
const char* stylesheet();

// <!doctype html> … <body><main> with the stylesheet inline; page_end closes them.
std::string page_begin(const std::string& title);
std::string page_end(const std::string& footer_html);

// A cell: text is escaped unless raw; numeric cells are right-aligned.
struct Cell {
    std::string content;
    bool numeric = false;
    bool raw = false;
    std::string css_class;
};
Cell text_cell(const std::string& text);
Cell num_cell(double value);
Cell json_cell(const nlohmann::json& value);  // numeric when value is a number
Cell raw_cell(const std::string& html, bool numeric = false);

// align_numbers = false for key/value tables, whose value column mixes text and numbers.
std::string table(const std::vector<std::string>& header,
                  const std::vector<std::vector<Cell>>& rows, const std::string& caption = "",
                  bool align_numbers = true);

// <figure><img src=… width height alt><figcaption>…</figcaption></figure>
std::string figure(const std::string& src, const std::string& alt, const std::string& caption_html,
                   std::optional<PixelSize> size, const std::string& css_class = "");

// Library and build versions known at compile time (and oneDNN at run time).
nlohmann::json library_versions();

}  // namespace lm::html
