// The one CSV reader and writer of the project (poses.csv, history.csv, latent.csv).
// Form: one record a line ("\n" or "\r\n"), fields separated by ',', a field may be
// double-quoted (a comma inside is kept, "" inside is one quote); no line breaks inside a field.
// Blank lines are skipped but counted, so every row knows its line in the file.
// Every failure is an InputError "<file>:<line>: ..." naming the field and what was expected.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace lm {

// One record. `file` and `line` (1-based) say where it came from, for error messages.
struct CsvRow {
    std::string file;
    int line = 0;
    std::vector<std::string> fields;

    std::string where() const;  // "<file>:<line>"
    // requires: column < fields.size().
    // ensures: a finite number (spaces around it allowed); else InputError
    // "<file>:<line>: field '<name>': expected a finite number, found '<text>'".
    double number(std::size_t column, const std::string& name) const;
    // The same for an integer in int's range.
    int integer(std::size_t column, const std::string& name) const;
    // ensures: fields.size() == count; else InputError "<where>: expected <count>
    // comma-separated values (<what>), found <n>".
    void expect_fields(std::size_t count, const std::string& what) const;
};

struct CsvTable {
    std::string file;
    std::vector<std::string> header;  // the first non-blank line's fields, spaces trimmed
    std::vector<CsvRow> rows;         // every later non-blank line
};

// throws InputError naming the file when it cannot be read, and "<file>:<line>" for a quoted
// field left open. An empty file gives an empty header: the caller says what it expected.
CsvTable read_csv(const std::filesystem::path& file);
// The same over text already read; `file` only names it in errors.
CsvTable parse_csv(std::string_view text, const std::string& file);

// One line's fields. ensures: ok is false when a quoted field is left open.
std::vector<std::string> split_csv_line(std::string_view line, bool& ok);

// A field as written: quoted when it holds ',', '"' or a line break.
std::string csv_field(std::string_view text);

}  // namespace lm
