// The argument parser and parse_size.
#include "args.hpp"

#include <gtest/gtest.h>

#include "ingest_support.hpp"
#include "lf/error.hpp"

namespace lf::test {
namespace {

TEST(Args, PositionalsOptionsAndFlags) {
  const Args a({"hci", "dir", "-o", "out.lf", "--quiet", "--size=64x32", "-0.5", "--set", "a=1",
                "--set", "b=2", "--", "--not-an-option"},
               {"-o", "--size", "--set"}, {"--quiet", "--verbose"}, {"--set"});
  EXPECT_EQ(a.positional(), (std::vector<std::string>{"hci", "dir", "-0.5", "--not-an-option"}));
  EXPECT_EQ(a.value("-o"), "out.lf");
  EXPECT_EQ(a.value("--size"), "64x32");
  EXPECT_EQ(a.values("--set"), (std::vector<std::string>{"a=1", "b=2"}));
  EXPECT_TRUE(a.flag("--quiet"));
  EXPECT_FALSE(a.flag("--verbose"));
  EXPECT_FALSE(a.value("--missing"));
  EXPECT_TRUE(a.values("--missing").empty());
  EXPECT_EQ(a.need(1, "a folder"), "dir");
  EXPECT_EQ(a.need_value("-o"), "out.lf");
  EXPECT_EQ(error_of([&] { a.need(4, "the scene file"); }), "missing the scene file");
  EXPECT_EQ(error_of([&] { a.need_value("--size2"); }), "missing option --size2");
}

TEST(Args, BadCommandLinesAreClearErrors) {
  EXPECT_EQ(error_of([] {
              Args({"x", "--fast"}, {"-o"}, {"--quiet"});
            }),
            "unknown option '--fast' (options here: -o VALUE, --quiet)");
  EXPECT_EQ(error_of([] { Args({"x", "-o"}, {"-o"}, {}); }), "option -o needs a value");
  EXPECT_EQ(error_of([] {
              Args({"-o", "a", "-o", "b"}, {"-o"}, {});
            }),
            "option -o is given more than once");
  EXPECT_EQ(error_of([] { Args({"--quiet=yes"}, {}, {"--quiet"}); }),
            "option --quiet takes no value");
}

TEST(ParseSize, AcceptsWxHAndNamesTheOptionOtherwise) {
  int w = 0, h = 0;
  parse_size("512x256", "--size", &w, &h);
  EXPECT_EQ(w, 512);
  EXPECT_EQ(h, 256);
  parse_size("3X4", "--size", &w, &h);
  EXPECT_EQ(w, 3);
  EXPECT_EQ(h, 4);
  EXPECT_EQ(error_of([&] { parse_size("512", "--size", &w, &h); }),
            "--size: expected WxH such as 512x512, got '512'");
  for (const char* bad : {"x5", "5x", "axb", "5x5x5", "-5x5", "5 x 5", "99999999x2", ""}) {
    EXPECT_NE(error_of([&] { parse_size(bad, "--size", &w, &h); }).find("--size: "),
              std::string::npos)
        << bad;
  }
  EXPECT_EQ(error_of([&] { parse_size("0x5", "--size", &w, &h); }),
            "--size: width and height must be at least 1, got '0x5'");
  EXPECT_EQ(w, 3);  // unchanged by a failed parse
}

}  // namespace
}  // namespace lf::test
