// UTF-8 decoding and encoding, the one markup escaper of every document the project writes
// (the report's and comparison's HTML, report/html.h, and the SVG figures,
// render/gl/svg_canvas.h), and the one base64 encoder of the data URIs both embed.
#pragma once

#include <string>
#include <string_view>

namespace lm {

// Decodes UTF-8; invalid bytes become U+FFFD.
std::u32string decode_utf8(std::string_view text);

// Appends the UTF-8 encoding of one code point.
void append_utf8(std::string& out, char32_t code);

enum class Markup {
    html,  // bytes as they are; ' as &#39;
    xml,   // invalid UTF-8 becomes U+FFFD, characters XML 1.0 forbids are dropped; ' as &apos;
};

// Text escaped for markup: &, <, >, " and ' as entities, the rest as `markup` says.
std::string escape_markup(std::string_view text, Markup markup);

// XML text escaping (&, <, >, ", '); invalid UTF-8 bytes become U+FFFD so the document parses.
inline std::string xml_escape(std::string_view text) {
    return escape_markup(text, Markup::xml);
}

// Standard base64 (RFC 4648 alphabet, '=' padding, no line breaks).
std::string base64(std::string_view bytes);

}  // namespace lm
