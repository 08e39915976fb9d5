// The one CSV reader (core/common/csv.h): round trips through csv_field, quoted fields, blank
// lines and line numbers, and the InputError of every bad row.
#include <catch2/catch.hpp>

#include "core/common/csv.h"
#include "core/common/error.h"
#include "core/common/files.h"
#include "tests/support.h"

using namespace lm;
using Catch::Matchers::Contains;

TEST_CASE("csv: fields written by csv_field read back unchanged", "[common][csv]") {
    const std::vector<std::string> values = {"plain",    "a, b", "say \"hi\"", "",
                                             " spaced ", "\"",   ","};
    std::string line;
    for (const auto& v : values) {
        if (!line.empty()) line += ',';
        line += csv_field(v);
    }
    bool ok = false;
    CHECK(split_csv_line(line, ok) == values);
    CHECK(ok);

    test::TempDir dir("csv");
    write_file_atomic(dir / "t.csv", "name,value\r\n" + csv_field("x, y") + ",1.5\r\n");
    const CsvTable table = read_csv(dir / "t.csv");
    CHECK(table.header == std::vector<std::string>{"name", "value"});
    REQUIRE(table.rows.size() == 1);
    CHECK(table.rows[0].fields[0] == "x, y");
    CHECK(table.rows[0].number(1, "value") == 1.5);
}

TEST_CASE("csv: quoted fields, blank lines and line numbers", "[common][csv]") {
    const CsvTable table = parse_csv(" a , b \n\n1,\"two, \"\"2\"\"\"\n  \n 3 ,4\n", "mem.csv");
    CHECK(table.header == std::vector<std::string>{"a", "b"});  // header names trimmed
    REQUIRE(table.rows.size() == 2);
    CHECK(table.rows[0].line == 3);
    CHECK(table.rows[0].fields[1] == "two, \"2\"");
    CHECK(table.rows[1].line == 5);
    CHECK(table.rows[1].integer(0, "a") == 3);  // spaces around a number are allowed
    CHECK(table.rows[1].where() == "mem.csv:5");
    CHECK(parse_csv("", "empty.csv").header.empty());
    CHECK(parse_csv("a,\n", "t.csv").header == std::vector<std::string>{"a", ""});
}

TEST_CASE("csv: bad rows name the file, the line, the field and what was expected",
          "[common][csv]") {
    const CsvTable table = parse_csv("n,x\n1,nan\n2,inf\n3,\n4,1.5e\n1e99999,1\n2.5,1\n", "b.csv");
    REQUIRE(table.rows.size() == 6);
    CHECK_THROWS_WITH(table.rows[0].number(1, "x"),
                      "b.csv:2: field 'x': expected a finite number, found 'nan'");
    CHECK_THROWS_WITH(table.rows[1].number(1, "x"), Contains("b.csv:3") && Contains("'inf'"));
    CHECK_THROWS_WITH(table.rows[2].number(1, "x"), Contains("b.csv:4") && Contains("found ''"));
    CHECK_THROWS_WITH(table.rows[3].number(1, "x"), Contains("b.csv:5") && Contains("'1.5e'"));
    CHECK_THROWS_WITH(table.rows[4].integer(0, "n"),
                      "b.csv:6: field 'n': expected an integer, found '1e99999'");
    CHECK_THROWS_WITH(table.rows[5].integer(0, "n"), Contains("expected an integer"));
    CHECK_THROWS_WITH(table.rows[0].expect_fields(3, "n,x,y"),
                      "b.csv:2: expected 3 comma-separated values (n,x,y), found 2");
    CHECK_THROWS_AS(table.rows[0].number(1, "x"), InputError);

    CHECK_THROWS_WITH(parse_csv("a,b\n1,\"open\n", "q.csv"),
                      Contains("q.csv:2") && Contains("quoted field"));
    test::TempDir dir("csv");
    CHECK_THROWS_WITH(read_csv(dir / "absent.csv"), Contains("absent.csv"));
}
