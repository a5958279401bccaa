// `idog keygen FILE --owner USER`: the key made by root for the service's user, and nothing left
// behind when it cannot be given.
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "app/commands/guide_app.hpp"

namespace idog::app {
namespace {
namespace fs = std::filesystem;

fs::path KeyPath(const char* name) {
  return fs::temp_directory_path() /
         (std::string("idog_keygen_") + name + "_" + std::to_string(::getpid()));
}

TEST(Keygen, AKeyGivenToAUserIsTheirsAndReadableOnlyByThem) {
  if (::geteuid() != 0) GTEST_SKIP() << "only root can give a file to another user";
  const passwd* nobody = ::getpwnam("nobody");
  ASSERT_NE(nobody, nullptr);
  const uid_t uid = nobody->pw_uid;
  const gid_t gid = nobody->pw_gid;
  const fs::path key = KeyPath("owned");
  fs::remove(key);
  ASSERT_TRUE(MakeKeyFile(key.string(), "nobody").ok());
  struct stat st{};
  ASSERT_EQ(::stat(key.c_str(), &st), 0);
  EXPECT_EQ(st.st_uid, uid);
  EXPECT_EQ(st.st_gid, gid);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(fs::file_size(key), 65u);  // 64 hex digits and a newline.
  fs::remove(key);
  // USER:GROUP gives the group named.
  ASSERT_TRUE(MakeKeyFile(key.string(), "nobody:root").ok());
  ASSERT_EQ(::stat(key.c_str(), &st), 0);
  EXPECT_EQ(st.st_uid, uid);
  EXPECT_EQ(st.st_gid, 0u);
  fs::remove(key);
}

TEST(Keygen, AnOwnerThatIsNotThereLeavesNoKey) {
  const fs::path key = KeyPath("nobody_there");
  fs::remove(key);
  const Status s = MakeKeyFile(key.string(), "idog-no-such-user");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no user \"idog-no-such-user\""), std::string::npos) << s.message();
  EXPECT_FALSE(fs::exists(key));
  const Status g = MakeKeyFile(key.string(), "root:idog-no-such-group");
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.message().find("no group"), std::string::npos) << g.message();
  EXPECT_FALSE(fs::exists(key));
  // Without an owner: the caller's, 0600, and never over a key that is there.
  ASSERT_TRUE(MakeKeyFile(key.string()).ok());
  struct stat st{};
  ASSERT_EQ(::stat(key.c_str(), &st), 0);
  EXPECT_EQ(st.st_uid, ::geteuid());
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_FALSE(MakeKeyFile(key.string()).ok());
  fs::remove(key);
}

}  // namespace
}  // namespace idog::app
