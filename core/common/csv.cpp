#include "core/common/csv.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>

#include "core/common/error.h"
#include "core/common/files.h"

namespace lm {

namespace {

std::string trim(std::string_view s) {
    const auto a = s.find_first_not_of(" \t");
    if (a == std::string_view::npos) return "";
    const auto b = s.find_last_not_of(" \t");
    return std::string(s.substr(a, b - a + 1));
}

[[noreturn]] void bad_value(const CsvRow& row, const std::string& name, const char* expected,
                            const std::string& text) {
    throw_input_error(row.where(),
                      "field '" + name + "': expected " + expected + ", found '" + text + "'");
}

}  // namespace

std::string CsvRow::where() const {
    return file + ":" + std::to_string(line);
}

double CsvRow::number(std::size_t column, const std::string& name) const {
    LM_CHECK(column < fields.size(), "CsvRow::number: column out of range");
    const std::string text = trim(fields[column]);
    char* end = nullptr;
    const double value = text.empty() ? NAN : std::strtod(text.c_str(), &end);
    // "nan" and "inf" parse, and are refused like any other non-number.
    if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value))
        bad_value(*this, name, "a finite number", fields[column]);
    return value;
}

int CsvRow::integer(std::size_t column, const std::string& name) const {
    LM_CHECK(column < fields.size(), "CsvRow::integer: column out of range");
    const std::string text = trim(fields[column]);
    char* end = nullptr;
    errno = 0;
    const long value = text.empty() ? 0 : std::strtol(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || value < INT_MIN ||
        value > INT_MAX)
        bad_value(*this, name, "an integer", fields[column]);
    return static_cast<int>(value);
}

void CsvRow::expect_fields(std::size_t count, const std::string& what) const {
    if (fields.size() != count)
        throw_input_error(where(), "expected " + std::to_string(count) +
                                       " comma-separated values (" + what + "), found " +
                                       std::to_string(fields.size()));
}

std::vector<std::string> split_csv_line(std::string_view line, bool& ok) {
    std::vector<std::string> fields;
    std::string field;
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            ++i;
        } else if (c == '"') {
            quoted = !quoted;
        } else if (c == ',' && !quoted) {
            fields.push_back(std::move(field));
            field.clear();
        } else {
            field += c;
        }
    }
    ok = !quoted;
    fields.push_back(std::move(field));
    return fields;
}

CsvTable parse_csv(std::string_view text, const std::string& file) {
    CsvTable table;
    table.file = file;
    bool header_read = false;
    int number = 0;
    for (std::size_t begin = 0; begin < text.size();) {
        std::size_t end = text.find('\n', begin);
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = text.substr(begin, end - begin);
        begin = end + 1;
        ++number;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (trim(line).empty()) continue;
        CsvRow row{file, number, {}};
        bool ok = true;
        row.fields = split_csv_line(line, ok);
        if (!ok) throw_input_error(row.where(), "a quoted field is not closed (expected '\"')");
        if (!header_read) {
            for (auto& name : row.fields) name = trim(name);
            table.header = std::move(row.fields);
            header_read = true;
        } else {
            table.rows.push_back(std::move(row));
        }
    }
    return table;
}

CsvTable read_csv(const std::filesystem::path& file) {
    return parse_csv(read_file(file), file.string());
}

std::string csv_field(std::string_view text) {
    if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
    std::string out = "\"";
    for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

}  // namespace lm
