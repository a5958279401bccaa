// The recorded sessions' folders (app/bus/recorder.hpp): named by when they began, never one
// over another, the oldest removed first within the limits, nothing else ever removed.
#include "app/bus/recorder.hpp"

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/test_dir.hpp"

namespace idog::app {
namespace {

namespace fs = std::filesystem;

void MakeSession(const fs::path& folder, std::size_t bytes) {
  fs::create_directories(folder);
  std::ofstream(folder / "events.jsonl") << std::string(bytes, 'x');
}

std::chrono::system_clock::time_point At(int year, int month, int day, int h, int m, int s) {
  std::tm t{};
  t.tm_year = year - 1900;
  t.tm_mon = month - 1;
  t.tm_mday = day;
  t.tm_hour = h;
  t.tm_min = m;
  t.tm_sec = s;
  t.tm_isdst = -1;
  return std::chrono::system_clock::from_time_t(std::mktime(&t));
}

TEST(RecordedSessions, AreNamedByWhenTheyBeganAndNeverShareAFolder) {
  const fs::path root = test::FreshTestDir("sessions");
  const auto began = At(2026, 12, 25, 10, 6, 47);
  const fs::path first = NewSessionFolder(root, began);
  EXPECT_EQ(first, root / "2026-12-25_10-06-47");
  MakeSession(first, 10);
  const fs::path second = NewSessionFolder(root, began);
  EXPECT_EQ(second, root / "2026-12-25_10-06-47-2");
  MakeSession(second, 10);
  EXPECT_EQ(NewSessionFolder(root, began), root / "2026-12-25_10-06-47-3");
  fs::remove_all(root);
}

TEST(RecordedSessions, OnlySessionsCountOldestFirst) {
  const fs::path root = test::FreshTestDir("sessions");
  MakeSession(root / "2026-12-25_10-00-00-10", 1);
  MakeSession(root / "2026-12-25_10-00-00-2", 1);
  MakeSession(root / "2026-12-25_10-00-00", 1);
  MakeSession(root / "2025-01-01_00-00-00", 1);
  MakeSession(root / "notes", 1);                        // Not a session's name.
  fs::create_directories(root / "2024-01-01_00-00-00");  // No events: not a session.
  std::ofstream(root / "2023-01-01_00-00-00") << "a file";
  const auto sessions = RecordedSessions(root);
  ASSERT_EQ(sessions.size(), 4u);
  EXPECT_EQ(sessions[0].filename(), "2025-01-01_00-00-00");
  EXPECT_EQ(sessions[1].filename(), "2026-12-25_10-00-00");
  EXPECT_EQ(sessions[2].filename(), "2026-12-25_10-00-00-2");
  EXPECT_EQ(sessions[3].filename(), "2026-12-25_10-00-00-10");
  fs::remove_all(root);
}

TEST(RecordedSessions, TheOldestGoFirstToKeepTheCountAndTheSize) {
  const fs::path root = test::FreshTestDir("sessions");
  for (int i = 1; i <= 5; ++i)
    MakeSession(root / ("2026-12-0" + std::to_string(i) + "_08-00-00"), 1000);
  const fs::path current = root / "2026-12-06_08-00-00";
  MakeSession(current, 1000);
  MakeSession(root / "notes", 50000);
  // At most 4 with the current one: the two oldest go.
  auto removed = PruneSessions(root, current, 4, 1'000'000);
  ASSERT_EQ(removed.size(), 2u);
  EXPECT_EQ(removed[0].filename(), "2026-12-01_08-00-00");
  EXPECT_EQ(removed[1].filename(), "2026-12-02_08-00-00");
  // 2500 bytes in all: only the current one and the newest other fit.
  removed = PruneSessions(root, current, 20, 2500);
  ASSERT_EQ(removed.size(), 2u);
  EXPECT_EQ(removed[1].filename(), "2026-12-04_08-00-00");
  // However small the limit, the current session and what is not a session stay.
  removed = PruneSessions(root, current, 1, 1);
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_TRUE(fs::exists(current));
  EXPECT_TRUE(fs::exists(root / "notes"));
  EXPECT_EQ(RecordedSessions(root), std::vector<fs::path>{current});
  fs::remove_all(root);
}

}  // namespace
}  // namespace idog::app
