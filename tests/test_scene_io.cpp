// The plumbing helpers every reader and every grid option share: reading a file whole (refusing
// what is not a regular file without blocking, bounded by the caller's limit) and parsing a grid
// of values.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "animat/scenes/io/read_file.hpp"
#include "animat/scenes/text.hpp"
#include "paths.hpp"

namespace {

namespace fs = std::filesystem;
namespace io = animat::scenes::io;
namespace text = animat::scenes::text;

std::string read_error(const fs::path& file, std::uintmax_t limit) {
  try {
    io::read_file(file, limit, "scene file");
  } catch (const io::ReadError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SceneIo, ReadsARegularFileWhole) {
  const auto dir = animat::test::scratch_dir("io-read");
  const std::string bytes = std::string("a\0b\r\n", 5) + std::string(100000, 'x');
  animat::test::write_file(dir / "f", bytes);
  EXPECT_EQ(io::read_file(dir / "f", bytes.size(), "scene file"), bytes);
  animat::test::write_file(dir / "empty", "");
  EXPECT_EQ(io::read_file(dir / "empty", 0, "scene file"), "");
  // A symbolic link to a regular file is read through.
  fs::create_symlink(dir / "f", dir / "link");
  EXPECT_EQ(io::read_file(dir / "link", bytes.size(), "scene file"), bytes);
}

// The head of a file: its first bytes whatever its size, with read_file's checks.
TEST(SceneIo, ReadsTheHeadOfAFileOfAnySize) {
  const auto dir = animat::test::scratch_dir("io-head");
  const std::string bytes = std::string(5000, 'y') + "z";
  animat::test::write_file(dir / "f", bytes);
  EXPECT_EQ(io::read_file_head(dir / "f", 10, "checkpoint"), bytes.substr(0, 10));
  EXPECT_EQ(io::read_file_head(dir / "f", bytes.size(), "checkpoint"), bytes);
  EXPECT_EQ(io::read_file_head(dir / "f", 1u << 20, "checkpoint"), bytes);
  EXPECT_EQ(io::read_file_head(dir / "f", 0, "checkpoint"), "");
  try {
    io::read_file_head(dir, 10, "checkpoint");
    ADD_FAILURE() << "a directory is refused";
  } catch (const io::ReadError& e) {
    EXPECT_EQ(std::string(e.what()), dir.string() + ": not a regular file (a directory)");
  }
}

TEST(SceneIo, NamesAMissingFile) {
  const auto dir = animat::test::scratch_dir("io-missing");
  EXPECT_EQ(read_error(dir / "nope.toml", 10), (dir / "nope.toml").string() + ": no such scene file");
  EXPECT_EQ(read_error(dir / "nope" / "x.toml", 10), (dir / "nope" / "x.toml").string() + ": no such scene file");
}

TEST(SceneIo, RefusesWhatIsNotARegularFileWithoutBlocking) {
  const auto dir = animat::test::scratch_dir("io-kinds");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  // No writer ever opens the FIFO: a reader that opened it blocking would never return.
  EXPECT_EQ(read_error(dir / "fifo", 1000), (dir / "fifo").string() + ": not a regular file (a FIFO)");
  EXPECT_EQ(read_error(dir, 1000), dir.string() + ": not a regular file (a directory)");
  EXPECT_EQ(read_error("/dev/zero", 1000), "/dev/zero: not a regular file (a character device)");
  const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(s, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::string sock = (dir / "sock").string();
  ASSERT_LT(sock.size(), sizeof addr.sun_path);
  sock.copy(addr.sun_path, sock.size());
  ASSERT_EQ(::bind(s, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  EXPECT_EQ(read_error(sock, 1000), sock + ": not a regular file (a socket)");
  ::close(s);
  EXPECT_THROW(io::require_regular_file(dir / "fifo", "trace"), io::ReadError);
  EXPECT_THROW(io::require_regular_file("/dev/zero", "trace"), io::ReadError);
  animat::test::write_file(dir / "ok", "x");
  EXPECT_NO_THROW(io::require_regular_file(dir / "ok", "trace"));
}

TEST(SceneIo, TheLimitIsNamedWithTheSize) {
  const auto dir = animat::test::scratch_dir("io-limit");
  animat::test::write_file(dir / "big", std::string(2049, 'x'));
  EXPECT_EQ(read_error(dir / "big", 2048),
            (dir / "big").string() + ": is 2049 bytes; a scene file may be at most 2048 bytes (2 KiB)");
  EXPECT_EQ(read_error(dir / "big", 1000),
            (dir / "big").string() + ": is 2049 bytes; a scene file may be at most 1000 bytes");
  EXPECT_EQ(io::read_file(dir / "big", 2049, "scene file").size(), 2049u);
  EXPECT_EQ(io::byte_limit_text(16u << 20), "16777216 bytes (16 MiB)");
  EXPECT_EQ(io::byte_limit_text(3ull << 30), "3221225472 bytes (3 GiB)");
}

TEST(SceneIo, AnUnreadableFileIsNamed) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads any file";
  const auto dir = animat::test::scratch_dir("io-unreadable");
  animat::test::write_file(dir / "secret", "x");
  fs::permissions(dir / "secret", fs::perms::none);
  const std::string e = read_error(dir / "secret", 10);
  EXPECT_EQ(e.rfind((dir / "secret").string() + ": cannot be read (", 0), 0u) << e;
}

std::vector<double> values(std::string_view spec, std::size_t max = 1000) {
  std::vector<double> v;
  for (const auto& p : text::parse_grid(spec, max)) v.push_back(p.value);
  return v;
}

std::string grid_error(std::string_view spec, std::size_t max = 1000) {
  try {
    text::parse_grid(spec, max);
  } catch (const text::GridError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SceneGrid, RangesIncludeTheirStopAndListsKeepTheirText) {
  EXPECT_EQ(values("1:2:0.5"), (std::vector<double>{1, 1.5, 2}));
  // 0.8 / 0.1 is not exactly 8 in binary; the stop is on the grid all the same.
  const auto r = text::parse_grid("0.2:1.0:0.1", 100);
  ASSERT_EQ(r.size(), 9u);
  EXPECT_EQ(r[3].value, 0.2 + 3 * 0.1);
  EXPECT_EQ(r[3].text, "0.5");
  EXPECT_EQ(r.back().text, "1");
  EXPECT_EQ(values("1:1.99:0.5"), (std::vector<double>{1, 1.5}));
  const auto l = text::parse_grid(" 1.50 , 3,+4e0", 10);
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(l[0].text, "1.50");
  EXPECT_EQ(l[2].value, 4.0);
  EXPECT_EQ(values("7"), std::vector<double>{7});
}

TEST(SceneGrid, EveryMistakeHasItsReason) {
  EXPECT_EQ(grid_error("1:5:0"), "STEP must be > 0");
  EXPECT_EQ(grid_error("1:5:-1"), "STEP must be > 0");
  EXPECT_EQ(grid_error("1:5"), "a range is START:STOP:STEP, three finite numbers");
  EXPECT_EQ(grid_error("1:5:1:2"), "a range is START:STOP:STEP, three finite numbers");
  EXPECT_EQ(grid_error("1:inf:1"), "a range is START:STOP:STEP, three finite numbers");
  EXPECT_EQ(grid_error("5:1:1"), "STOP must be >= START");
  EXPECT_EQ(grid_error("1,x"), "'x' is not a finite number");
  EXPECT_EQ(grid_error("1,,2"), "'' is not a finite number");
  EXPECT_EQ(grid_error("nan"), "'nan' is not a finite number");
  EXPECT_EQ(grid_error("0:1:1e-9"), "more than 1000 values");
  EXPECT_EQ(grid_error("0:1e300:1e-300"), "more than 1000 values");
  EXPECT_EQ(grid_error("1,2,3", 2), "more than 2 values");
  EXPECT_EQ(grid_error("1:3:1", 2), "more than 2 values");
  EXPECT_EQ(values("1:2:1", 2), (std::vector<double>{1, 2}));
}

// A table cell: the format's text of a value, "-" for none and for NaN or an infinity (a failed
// run's speed), never "nan" in a table.
TEST(SceneText, ATableCellIsTheFormattedValueOrADash) {
  EXPECT_EQ(text::table_cell(0.12345, "%.3f"), "0.123");
  EXPECT_EQ(text::table_cell(-2.5, "%.2f"), "-2.50");
  EXPECT_EQ(text::table_cell(std::nullopt, "%.3f"), "-");
  EXPECT_EQ(text::table_cell(std::nan(""), "%.3f"), "-");
  EXPECT_EQ(text::table_cell(-std::numeric_limits<double>::infinity(), "%.3f"), "-");
}

}  // namespace
