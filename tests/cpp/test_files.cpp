// The files around a run (io/files.hpp): identity, temporary names, which targets may be written, and
// work in a child process.
#include "chute/io/files.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

namespace fs = std::filesystem;
using namespace chute::files;

namespace {

class Files : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "chute_files_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir = tmpl;
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string file(const std::string& name) const { return (dir / name).string(); }
  void touch(const std::string& name) const { std::ofstream(file(name)) << "text\n"; }
  fs::path dir;
};

TEST_F(Files, SameFileByIdentity) {
  touch("a.h5");
  fs::create_hard_link(file("a.h5"), file("hard.h5"));
  fs::create_directory_symlink(dir, file("via"));
  EXPECT_TRUE(same_file(file("a.h5"), file("hard.h5")));
  EXPECT_TRUE(same_file(file("a.h5"), file("via/a.h5")));
  EXPECT_TRUE(same_file(file("new.h5"), file("via/new.h5")));  // not there yet: its folder and name
  EXPECT_TRUE(same_file(file("new.h5"), (dir / "." / "new.h5").string()));
  EXPECT_FALSE(same_file(file("a.h5"), file("new.h5")));
  EXPECT_FALSE(same_file(file("new.h5"), file("other.h5")));
}

TEST_F(Files, PathsThatCannotBeResolvedAreNeverTheSame) {
  const std::string long_name(300, 'a');
  EXPECT_FALSE(same_file(file(long_name), file(long_name)));  // ENAMETOOLONG: nothing to compare
  EXPECT_FALSE(same_file(file("missing/out.h5"), file("missing/out.h5")));
  EXPECT_FALSE(same_file("", ""));
  fs::create_symlink(file("nowhere"), file("dangling"));
  EXPECT_FALSE(same_file(file("dangling"), file("dangling")));
}

TEST_F(Files, TemporaryNamesAreRandomAndFitTheFileSystem) {
  std::set<std::string> names;
  for (int i = 0; i < 20; ++i) names.insert(temporary_name(file("out.h5")));
  EXPECT_EQ(names.size(), 20u);
  for (const std::string& n : names) {
    EXPECT_EQ(folder_of(n), dir.string());
    EXPECT_EQ(name_of(n).rfind("out.h5.tmp-", 0), 0u) << n;
    EXPECT_EQ(name_of(n).size(), std::string("out.h5.tmp-").size() + 8) << n;
  }
  const std::string long_name = std::string(250, 'x') + ".h5";  // valid; its temporary name is cut
  const std::string t = temporary_name(file(long_name));
  EXPECT_LE(name_of(t).size(), name_max(dir.string()));
  EXPECT_EQ(name_of(t).rfind("xxxx", 0), 0u);
  // αβγδεζη after 241 bytes: the cut at 242 would fall inside α
  const std::string greek = std::string(241, 'x') + "\xce\xb1\xce\xb2\xce\xb3\xce\xb4\xce\xb5\xce\xb6\xce\xb7.h5";
  const std::string g = name_of(temporary_name(file(greek)));
  const std::size_t cut = g.find(".tmp-");
  ASSERT_NE(cut, std::string::npos);
  EXPECT_EQ((cut - 241) % 2, 0u) << "cut inside a two-byte character: " << g;
}

TEST_F(Files, NewNamesAndRegularFilesMayBeWritten) {
  EXPECT_EQ(why_not_writable(file("new.h5"), true), "");
  touch("old.h5");
  EXPECT_EQ(why_not_writable(file("old.h5"), true), "");
  EXPECT_EQ(why_not_writable(file(std::string(250, 'y') + ".h5"), true), "");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), {}), 1);  // the probe's file is gone
}

TEST_F(Files, TargetsThatAreNotRegularFilesAreRefused) {
  ASSERT_EQ(::mkfifo(file("fifo").c_str(), 0600), 0);
  EXPECT_NE(why_not_writable(file("fifo"), true).find("it is a FIFO (named pipe), not a regular file"),
            std::string::npos);
  EXPECT_NE(why_not_writable("/dev/null", true).find("it is a character device, not a regular file"),
            std::string::npos);
  EXPECT_NE(why_not_writable(dir.string(), true).find("it is a folder"), std::string::npos);
  touch("target.h5");
  fs::create_symlink(file("target.h5"), file("link.h5"));
  EXPECT_NE(why_not_writable(file("link.h5"), true).find("it is a symbolic link"), std::string::npos);
  touch("ro.h5");
  fs::permissions(file("ro.h5"), fs::perms::owner_read);
  EXPECT_EQ(why_not_writable(file("ro.h5"), true), "it is read-only");  // for root too: no write bit
}

TEST_F(Files, BadNamesAreRefusedWithTheReason) {
  EXPECT_EQ(why_not_writable("", true), "the file name is empty");
  EXPECT_EQ(why_not_writable(file("sub/"), true), "the name is a folder's, not a file's");
  EXPECT_EQ(why_not_writable(file(std::string(300, 'a')), true),
            "its name is 300 bytes long: allowed at most " + std::to_string(name_max(dir.string())));
  EXPECT_EQ(why_not_writable(file("missing/out.h5"), true), "folder '" + file("missing") + "' does not exist");
  touch("plain");
  EXPECT_EQ(why_not_writable(file("plain/out.h5"), true), "'" + file("plain") + "' is not a folder");
}

TEST_F(Files, RemoveOwnRemovesOnlyTheFileItWasGiven) {
  touch("mine.h5");
  const chute::FileId mine = entry_id(file("mine.h5"));
  touch("other.h5");
  remove_own(file("other.h5"), mine);  // another file at the name: kept
  remove_own(file("other.h5"), {});
  EXPECT_TRUE(fs::exists(file("other.h5")));
  fs::create_symlink(file("other.h5"), file("link.h5"));
  remove_own(file("link.h5"), file_id(file("link.h5")));  // the link's target's identity: the link is kept
  EXPECT_TRUE(fs::is_symlink(file("link.h5")));
  remove_own(file("mine.h5"), mine);
  EXPECT_FALSE(fs::exists(file("mine.h5")));
}

TEST(InChild, ReportsTextCrashAndTimeout) {
  const ChildOutcome ok = in_child([](int fd) { send(fd, "hello"); });
  EXPECT_TRUE(ok.ran);
  EXPECT_EQ(ok.text, "hello");
  EXPECT_EQ(ok.signal, 0);
  const ChildOutcome crash = in_child([](int fd) {
    send(fd, "before");
    std::raise(SIGSEGV);
  });
  EXPECT_EQ(crash.text, "before");
  EXPECT_EQ(crash.signal, SIGSEGV);
  const ChildOutcome hang = in_child([](int) { ::pause(); }, 0.2);
  EXPECT_TRUE(hang.timed_out);
  EXPECT_EQ(hang.signal, SIGKILL);
}

TEST(InChild, IgnoresTheFileSizeLimit) {
  // past ulimit -f a write fails with EFBIG instead of ending the process with SIGXFSZ
  const std::string path = (fs::temp_directory_path() / ("chute_fsize_" + std::to_string(::getpid()))).string();
  const ChildOutcome out = in_child([&](int fd) {
    const rlimit small{4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &small);
    const int f = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const std::string block(8192, 'x');
    const bool failed =
        ::write(f, block.data(), block.size()) == 4096 && ::write(f, block.data(), 1) < 0 && errno == EFBIG;
    send(fd, failed ? "EFBIG" : "no error");
  });
  fs::remove(path);
  EXPECT_EQ(out.signal, 0);
  EXPECT_EQ(out.text, "EFBIG");
}

}  // namespace
