#include "service/journal_log.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace probeless::service {
namespace {

TEST(JournalLog, PrioritiesFollowSdDaemon) {
  EXPECT_EQ(journal_priority(spdlog::level::critical), 2);
  EXPECT_EQ(journal_priority(spdlog::level::err), 3);
  EXPECT_EQ(journal_priority(spdlog::level::warn), 4);
  EXPECT_EQ(journal_priority(spdlog::level::info), 6);
  EXPECT_EQ(journal_priority(spdlog::level::debug), 7);
  EXPECT_EQ(journal_priority(spdlog::level::trace), 7);
  EXPECT_EQ(journal_line(spdlog::level::warn, "two\nlines"), "<4>two lines\n");
}

TEST(JournalLog, LevelNames) {
  EXPECT_EQ(parse_log_level("warning"), spdlog::level::warn);
  EXPECT_EQ(parse_log_level("error"), spdlog::level::err);
  EXPECT_EQ(parse_log_level("trace"), spdlog::level::trace);
  EXPECT_FALSE(parse_log_level("verbose"));
}

TEST(JournalLog, LoggerWritesPrefixedLinesAndFilters) {
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  auto previous = spdlog::default_logger();
  install_journal_logger(spdlog::level::info, out);
  spdlog::debug("hidden");
  spdlog::info("hello {}", 1);
  spdlog::error("bad");
  spdlog::set_default_logger(previous);
  std::rewind(out);
  char buf[256] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, out);
  std::fclose(out);
  EXPECT_EQ(std::string(buf, n), "<6>hello 1\n<3>bad\n");
}

}  // namespace
}  // namespace probeless::service
