#include "pins.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "errors.h"
#include "test_meshes.h"

namespace shellmorph {
namespace {

std::vector<int> parse(const std::string& text, int vertex_count = 100) {
  return parse_pin_list(text, "pins.txt", vertex_count);
}

void expect_parse_error(const std::string& text, const std::string& message,
                        int vertex_count = 100) {
  expect_error_containing<InputError>([&] { parse(text, vertex_count); }, {message});
}

TEST(PinsParse, WhitespaceAndCommas) {
  EXPECT_EQ(parse("3 1\t2\n7,8,,9 ,10\r\n"), (std::vector<int>{1, 2, 3, 7, 8, 9, 10}));
}

TEST(PinsParse, RangesAreInclusive) {
  EXPECT_EQ(parse("4-6, 9-9"), (std::vector<int>{4, 5, 6, 9}));
  EXPECT_EQ(parse("0-99").size(), 100u);
}

TEST(PinsParse, CommentsRunToEndOfLine) {
  EXPECT_EQ(parse("# left hand\n12 # thumb 13\n14#15\n#16"), (std::vector<int>{12, 14}));
}

TEST(PinsParse, DuplicatesAndOverlapsAreMerged) {
  EXPECT_EQ(parse("5 1-5 3-8 2 5 8"), (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8}));
}

TEST(PinsParse, LeadingZerosAreDecimal) { EXPECT_EQ(parse("010"), (std::vector<int>{10})); }

TEST(PinsParse, OutOfRange) {
  expect_parse_error("1\n2\n\n5301\n",
                     "pins.txt:4: vertex 5301 out of range (mesh has 5261 vertices)", 5261);
  expect_parse_error("100", "pins.txt:1: vertex 100 out of range (mesh has 100 vertices)");
  expect_parse_error("# x\n90-100", "pins.txt:2: vertex 100 out of range");
}

TEST(PinsParse, OverflowIsOutOfRangeNotWrapped) {
  expect_parse_error("4294967296", "pins.txt:1: vertex 4294967296 out of range");
  expect_parse_error("1 99999999999999999999999999",
                     "pins.txt:1: vertex 99999999999999999999999999 out of range");
  expect_parse_error("0-18446744073709551616", "out of range");
}

TEST(PinsParse, NotAnIndex) {
  expect_parse_error(
      "1\n2\nabc\n",
      "pins.txt:3: 'abc' is not a vertex index (expected an integer or a range a-b)");
  expect_parse_error("1.5", "pins.txt:1: '1.5' is not a vertex index");
  expect_parse_error("3-", "pins.txt:1: '3-' is not a vertex index");
  expect_parse_error("1-2-3", "pins.txt:1: '1-2-3' is not a vertex index");
  expect_parse_error("+4", "pins.txt:1: '+4' is not a vertex index");
  expect_parse_error("-", "pins.txt:1: '-' is not a vertex index");
}

TEST(PinsParse, NonPrintableBytesAreEscaped) {
  expect_parse_error(std::string("7 \x01z\xff", 5),
                     "pins.txt:1: '\\x01z\\xff' is not a vertex index");
  expect_parse_error(std::string("1\n\0", 3), "pins.txt:2: '\\x00' is not a vertex index");
}

TEST(PinsParse, Negative) {
  expect_parse_error("\n\n-5", "pins.txt:3: '-5' is negative (expected a vertex index from 0)");
}

TEST(PinsParse, ReversedRange) {
  expect_parse_error("1\n2\n3\n9-3",
                     "pins.txt:4: range 9-3 is reversed (expected a-b with a <= b)");
}

TEST(PinsParse, NoIndices) {
  expect_parse_error("# only a comment\n\n , ,\n",
                     "pins.txt: no vertex indices (expected at least one)");
  expect_parse_error("", "pins.txt: no vertex indices");
}

TEST(PinsParse, EmptyMeshHasNoValidIndex) {
  expect_parse_error("0", "pins.txt:1: vertex 0 out of range (mesh has 0 vertices)", 0);
}

TEST(PinsParse, RandomBytesNeverCrash) {
  // Bytes drawn mostly from the grammar's own alphabet reach deep paths.
  const std::string alphabet = "0123456789--,,  \n\n##\t\r";
  std::mt19937 random(12345);
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text(random() % 64, '\0');
    for (char& c : text) {
      c = (random() % 4 == 0) ? static_cast<char>(random() % 256)
                              : alphabet[random() % alphabet.size()];
    }
    try {
      const std::vector<int> pins = parse(text, 1000);
      ASSERT_FALSE(pins.empty());
      ASSERT_TRUE(std::is_sorted(pins.begin(), pins.end()));
      ASSERT_TRUE(std::adjacent_find(pins.begin(), pins.end()) == pins.end());
      ASSERT_GE(pins.front(), 0);
      ASSERT_LT(pins.back(), 1000);
    } catch (const InputError& error) {
      ASSERT_EQ(std::string(error.what()).rfind("pins.txt", 0), 0u) << error.what();
    }
  }
}

TEST(PinsRead, ReadsFileAndNamesItInMessages) {
  const std::string path = write_temp_file("pins.txt", "# feet\n0-2\n7\n");
  EXPECT_EQ(read_pin_list(path, 8), (std::vector<int>{0, 1, 2, 7}));
  const std::string bad = write_temp_file("bad_pins.txt", "1\n8\n");
  expect_error_containing<InputError>([&] { read_pin_list(bad, 8); },
                                      {bad + ":2: vertex 8 out of range (mesh has 8 vertices)"});
}

TEST(PinsRead, MissingFile) {
  const std::string path = temp_dir() + "/no_such_pins.txt";
  expect_error_containing<InputError>([&] { read_pin_list(path, 8); },
                                      {path + ": cannot open (No such file or directory)"});
}

TEST(PinsRead, DirectoryIsAnError) {
  expect_error_containing<InputError>([&] { read_pin_list(temp_dir(), 8); },
                                      {temp_dir() + ": cannot "});
}

}  // namespace
}  // namespace shellmorph
