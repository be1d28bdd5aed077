// The patient registry's files: ids that are safe as file names, nothing written for a refused
// one, private modes whatever the umask, and archive keeping what it moves.
#include "sessions/patient_registry.hpp"

#include <fstream>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "tests/sessions/synthetic_session.hpp"

namespace dorsa::sessions {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

unsigned mode_of(const fs::path& path) {
  struct stat st {};
  ::stat(path.c_str(), &st);
  return st.st_mode & 07777;
}

std::size_t files_under(const fs::path& root) {
  std::size_t n = 0;
  std::error_code ec;
  for (fs::recursive_directory_iterator it{root, ec}, end; !ec && it != end; it.increment(ec))
    n += it->is_regular_file() && it->path().filename() != ".lock" ? 1 : 0;
  return n;
}

TEST(PatientRegistry, HostileIdsAreRefusedAndNothingIsWritten) {
  TempDir tmp;
  const PatientRegistry registry{tmp.path() / "patients"};
  RegistryLock lock;
  ASSERT_TRUE(registry.lock(lock).ok());
  const std::vector<std::pair<std::string, std::string>> hostile{
      {"..", "`..`"},
      {"../evil", "`/`"},
      {"a/b", "`/`"},
      {"a\\b", "`\\`"},
      {"x..y", "`..`"},
      {".hidden", "starts with `.`"},
      {"-rf", "starts with `-`"},
      {"", "empty"},
      {std::string(65, 'a'), "at most 64"},
      {"tab\there", "control character"},
      {std::string{"nul\0x", 5}, "control character"},
      {"esc\x1b[2J", "control character"},
      {"del\x7f", "control character"},
      {"space here", "`space here`"},
      {"caf\xc3\xa9", "non-ASCII"},
      {"semi;colon", "`;`"},
  };
  for (const auto& [id, why] : hostile) {
    const Status s = registry.add(id, "id = \"x\"\n", lock);
    ASSERT_FALSE(s.ok()) << "accepted " << id;
    EXPECT_NE(s.error.find(why == "`space here`" ? "` `" : why), std::string::npos) << s.error;
  }
  EXPECT_EQ(files_under(tmp.path()), 0u);
  EXPECT_FALSE(fs::exists(tmp.path() / "evil.toml"));
  EXPECT_TRUE(registry.add(std::string(64, 'a'), "id = \"x\"\n", lock).ok());
}

TEST(PatientRegistry, IdsDifferingOnlyByCaseAreRefused) {
  TempDir tmp;
  const PatientRegistry registry{tmp.path()};
  RegistryLock lock;
  ASSERT_TRUE(registry.lock(lock).ok());
  ASSERT_TRUE(registry.add("P0042", "id = \"P0042\"\n", lock).ok());
  Status s = registry.add("p0042", "id = \"p0042\"\n", lock);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error.find("differs only by case from the existing patient 'P0042'"),
            std::string::npos)
      << s.error;
  s = registry.add("P0042", "id = \"P0042\"\n", lock);
  EXPECT_NE(s.error.find("already exists"), std::string::npos) << s.error;
  // Archived patients keep their id: no new patient may take it, in any case.
  ASSERT_TRUE(registry.archive("P0042", lock).ok());
  s = registry.add("p0042", "", lock);
  EXPECT_NE(s.error.find("(archived)"), std::string::npos) << s.error;
  RegisteredPatient found;
  s = registry.find("p0042", found);
  EXPECT_NE(s.error.find("did you mean 'P0042'"), std::string::npos) << s.error;
}

TEST(PatientRegistry, FilesArePrivateAndWritesReplaceWhole) {
  TempDir tmp;
  const mode_t old = ::umask(0);
  const PatientRegistry registry{tmp.path() / "home" / "patients"};
  RegistryLock lock;
  ASSERT_TRUE(registry.lock(lock).ok());
  ASSERT_TRUE(registry.add("p1", "id = \"p1\"\n", lock).ok());
  ::umask(old);
  EXPECT_EQ(mode_of(registry.root()), 0700u);
  EXPECT_EQ(mode_of(registry.root() / "archive"), 0700u);
  EXPECT_EQ(mode_of(registry.root() / "p1.toml"), 0600u);
  RegisteredPatient p;
  ASSERT_TRUE(registry.find("p1", p).ok());
  ASSERT_TRUE(registry.replace(p, "id = \"p1\"\nname = \"B\"\n", lock).ok());
  std::string text;
  ASSERT_TRUE(read_file(p.file, text).ok());
  EXPECT_EQ(text, "id = \"p1\"\nname = \"B\"\n");
  EXPECT_EQ(mode_of(p.file), 0600u);
  // No temp file left beside it.
  EXPECT_EQ(files_under(registry.root()), 1u);

  ASSERT_TRUE(registry.archive("p1", lock).ok());
  std::vector<RegisteredPatient> all;
  ASSERT_TRUE(registry.list(all).ok());
  ASSERT_EQ(all.size(), 1u);
  EXPECT_TRUE(all[0].archived);
  EXPECT_EQ(all[0].file, registry.root() / "archive" / "p1.toml");
  EXPECT_NE(registry.archive("p1", lock).error.find("already archived"), std::string::npos);
}

TEST(PatientRegistry, StrayFilesAreNotPatients) {
  TempDir tmp;
  const PatientRegistry registry{tmp.path()};
  RegistryLock lock;
  ASSERT_TRUE(registry.lock(lock).ok());
  ASSERT_TRUE(registry.add("p2", "id = \"p2\"\n", lock).ok());
  std::ofstream{tmp.path() / "p2.toml~"} << "backup";
  std::ofstream{tmp.path() / ".p2.toml.swp"} << "swap";
  std::ofstream{tmp.path() / "notes.txt"} << "x";
  std::vector<RegisteredPatient> all;
  ASSERT_TRUE(registry.list(all).ok());
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].id, "p2");
}

}  // namespace
}  // namespace dorsa::sessions
