// Writing files: the atomic writer (AtomicFileWriter, writeOutput) and the knitsim commands that
// use it, on the paths that are not a plain new file: symlinks, existing files with their modes,
// FIFOs and device nodes (made in a temporary folder: the real /dev is never touched), a full
// device, a file-size limit, long names, signals, and OBJ + MTL pairs written concurrently.
//
// The command-line tests run KNITSIM_EXE, or the executable named by the environment variable
// KNITSIM_TEST_EXE, so the same tests can be pointed at an older build to see them fail there.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "knitsim/errors.hpp"
#include "knitsim/io/export.hpp"
#include "knitsim/io/io.hpp"
#include "process.hpp"
#include "temp_dir.hpp"

namespace knitsim {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string exe() {
  const char* e = std::getenv("KNITSIM_TEST_EXE");
  return e != nullptr && *e != '\0' ? e : KNITSIM_EXE;
}

std::string shellQuoted(const fs::path& p) { return "'" + p.string() + "'"; }

test::ProcessResult knitsim(const std::string& args) {
  return test::runCommand(shellQuoted(exe()) + " " + args);
}

// Each test file's scratch folders carry its own prefix.
class TempDir : public test::TempDir {
 public:
  TempDir() : test::TempDir("knitsim_io") {}
};

void writeText(const fs::path& path, const std::string& text) {
  writeOutput(path.string(), [&](std::ostream& out) { out << text; });
}

mode_t modeOf(const fs::path& p) {
  struct stat st {};
  EXPECT_EQ(::lstat(p.c_str(), &st), 0) << p;
  return st.st_mode;
}

// Starts the knitsim executable with `args`, its output in `out` and `err`, SIGINT and SIGTERM at
// their defaults (a test runner may ignore them, and the child would inherit that).
pid_t spawn(const std::vector<std::string>& args, const fs::path& out, const fs::path& err) {
  const std::string program = exe();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, 1);
    ::dup2(e, 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(program.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

int waitFor(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

// What `knitsim points` prints on standard output: the bytes every other destination must get.
std::string pointsOnStdout() {
  const auto r = knitsim("points -o -");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("id,x,y,z\n"), std::string::npos) << r.out;
  return r.out;
}

// --- Symlinks, modes, standard output ---------------------------------------------------------

TEST(AtomicWrite, WritesThroughASymlinkToItsTarget) {
  TempDir dir;
  fs::create_directories(dir / "real");
  writeText(dir / "real" / "target.csv", "old\n");
  fs::create_symlink("real/target.csv", dir / "link.csv");  // relative, as users make them
  writeText(dir / "link.csv", "new\n");
  EXPECT_TRUE(fs::is_symlink(dir / "link.csv"));
  EXPECT_EQ(test::readFile(dir / "real" / "target.csv"), "new\n");
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"link.csv", "real"}));

  // The command line, through a chain of two links.
  fs::create_symlink("link.csv", dir / "link2.csv");
  const auto r = knitsim("points -o " + shellQuoted(dir / "link2.csv"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "link2.csv"));
  EXPECT_TRUE(fs::is_symlink(dir / "link.csv"));
  EXPECT_EQ(test::readFile(dir / "real" / "target.csv"), pointsOnStdout());
  std::set<std::string> inReal;
  for (const auto& e : fs::directory_iterator(dir / "real")) inReal.insert(e.path().filename());
  EXPECT_EQ(inReal, (std::set<std::string>{"target.csv"})) << "a temporary file was left";
}

TEST(AtomicWrite, CreatesTheTargetOfADanglingSymlink) {
  TempDir dir;
  fs::create_directories(dir / "sub");
  fs::create_symlink("sub/made.csv", dir / "dangling.csv");
  writeText(dir / "dangling.csv", "made\n");
  EXPECT_TRUE(fs::is_symlink(dir / "dangling.csv"));
  EXPECT_EQ(test::readFile(dir / "sub" / "made.csv"), "made\n");
}

TEST(AtomicWrite, KeepsTheModeOfAnExistingFile) {
  TempDir dir;
  for (const mode_t mode : {mode_t{0600}, mode_t{0640}, mode_t{0664}, mode_t{0700}, mode_t{0444}}) {
    const fs::path path = dir / ("m" + std::to_string(mode) + ".csv");
    writeText(path, "old\n");
    ASSERT_EQ(::chmod(path.c_str(), mode), 0);
    writeText(path, "new\n");
    EXPECT_EQ(modeOf(path) & 07777, mode) << std::oct << "mode 0" << mode;
    EXPECT_EQ(test::readFile(path), "new\n");
  }
  // And through the command line, for a mesh.
  const fs::path mesh = dir / "private.ply";
  writeText(mesh, "old\n");
  ASSERT_EQ(::chmod(mesh.c_str(), 0600), 0);
  const auto r = knitsim("export " + shellQuoted(mesh) + " -m 2 -n 2 --samples-per-loop 8 --sides 6");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(modeOf(mesh) & 07777, 0600u) << std::oct << (modeOf(mesh) & 07777);
  EXPECT_GT(fs::file_size(mesh), 100u);
}

TEST(AtomicWrite, NewFileGetsTheUsualMode) {
  TempDir dir;
  const mode_t mask = ::umask(022);
  writeText(dir / "new.csv", "x\n");
  ::umask(mask);
  EXPECT_EQ(modeOf(dir / "new.csv") & 07777, 0644u);
}

TEST(AtomicWrite, DashIsStandardOutputForTextCommands) {
  TempDir dir;
  for (const char* command : {"points", "curve", "path --samples-per-loop 4"}) {
    const auto r = test::runCommand("cd " + shellQuoted(dir.path()) + " && " + shellQuoted(exe()) + " " +
                                    command + " -m 2 -n 2 -o -");
    EXPECT_EQ(r.exitCode, 0) << command << ": " << r.err;
    EXPECT_GT(r.out.size(), 20u) << command;
    EXPECT_TRUE(r.err.empty()) << command << ": " << r.err;
  }
  EXPECT_TRUE(dir.entries().empty()) << "a file named '-' or a temporary was made";
}

// The process's own descriptors, as /proc/self/fd/N (what /dev/stdout links to; the test does not
// use /dev itself): written through the descriptor, so a shell's `>>` appends.
TEST(AtomicWrite, OwnDescriptorIsWrittenThroughAndAppends) {
  TempDir dir;
  const auto r = test::runCommand("cd " + shellQuoted(dir.path()) + " && printf 'first\\n' > log && " +
                                  shellQuoted(exe()) + " points -o /proc/self/fd/3 3>>log");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(test::readFile(dir / "log"), "first\n" + pointsOnStdout());
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"log"}));
}

// --- FIFOs and devices: written into, never replaced -----------------------------------------

// Runs `knitsim args...` (which write into the FIFO, maybe through a symlink to it) and returns
// what came through the FIFO, read as it is written.
std::string readThroughFifo(const fs::path& fifo, const std::vector<std::string>& args,
                            const TempDir& logs, int& status) {
  // Opened before the writer, without blocking: a FIFO opened for reading needs no writer yet.
  const int fd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  EXPECT_GE(fd, 0) << std::strerror(errno);
  const pid_t pid = spawn(args, logs / "out.txt", logs / "err.txt");
  std::string got;
  std::vector<char> buf(1 << 16);
  bool exited = false;
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  while (std::chrono::steady_clock::now() < deadline) {
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n > 0) {
      got.append(buf.data(), static_cast<std::size_t>(n));
      continue;
    }
    if (exited) break;  // one last read after the writer ended
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      continue;
    }
    std::this_thread::sleep_for(1ms);
  }
  if (!exited) {
    ::kill(pid, SIGKILL);
    status = waitFor(pid);
    ADD_FAILURE() << "the writer did not finish";
  }
  ::close(fd);
  return got;
}

bool exitedZero(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

TEST(AtomicWrite, WritesIntoAFifoInsteadOfReplacingIt) {
  TempDir dir;
  TempDir logs;
  const fs::path fifo = dir / "pipe.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  const std::string expected = pointsOnStdout();
  int status = 0;
  const std::string got = readThroughFifo(fifo, {"points", "-o", fifo.string()}, logs, status);
  EXPECT_TRUE(exitedZero(status)) << status << " " << test::readFile(logs / "err.txt");
  EXPECT_TRUE(S_ISFIFO(modeOf(fifo))) << "the FIFO was replaced";
  EXPECT_EQ(got, expected);
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"pipe.csv"}));

  // A symlink to the FIFO (as /dev/stdout is a symlink to a pipe): still written into.
  fs::create_symlink("pipe.csv", dir / "stdout");
  const std::string viaLink =
      readThroughFifo(fifo, {"points", "-o", (dir / "stdout").string()}, logs, status);
  EXPECT_TRUE(exitedZero(status)) << test::readFile(logs / "err.txt");
  EXPECT_TRUE(fs::is_symlink(dir / "stdout")) << "the symlink was replaced";
  EXPECT_TRUE(S_ISFIFO(modeOf(fifo))) << "the FIFO was replaced";
  EXPECT_EQ(viaLink, expected);
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"pipe.csv", "stdout"}));
}

TEST(AtomicWrite, WritesAMeshLargerThanThePipeBufferIntoAFifo) {
  // Megabytes: the writer blocks on a full pipe and goes on as it is read.
  TempDir dir;
  TempDir logs;
  const fs::path fifo = dir / "pipe.ply";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  int status = 0;
  const std::string got =
      readThroughFifo(fifo, {"export", fifo.string(), "-m", "20", "-n", "20"}, logs, status);
  EXPECT_TRUE(exitedZero(status)) << test::readFile(logs / "err.txt");
  EXPECT_GT(got.size(), std::size_t{1} << 20);
  EXPECT_EQ(got.rfind("ply\n", 0), 0u);
  EXPECT_TRUE(S_ISFIFO(modeOf(fifo)));
}

TEST(AtomicWrite, WritesIntoAUnixSocketInsteadOfReplacingIt) {
  TempDir dir;
  const fs::path path = dir / "listen.csv";
  const int listener = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(listener, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  ASSERT_LT(path.string().size(), sizeof address.sun_path);
  std::memcpy(address.sun_path, path.c_str(), path.string().size() + 1);
  ASSERT_EQ(::bind(listener, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0)
      << std::strerror(errno);
  ASSERT_EQ(::listen(listener, 1), 0);
  std::string got;
  std::thread server([&] {
    pollfd ready{listener, POLLIN, 0};
    if (::poll(&ready, 1, 60000) != 1) return;  // no writer came: the test fails below
    const int connection = ::accept(listener, nullptr, nullptr);
    char buf[4096];
    for (ssize_t n; (n = ::read(connection, buf, sizeof buf)) > 0;)
      got.append(buf, static_cast<std::size_t>(n));
    ::close(connection);
  });
  const auto r = knitsim("points -o " + shellQuoted(path));
  if (r.exitCode != 0 || !S_ISSOCK(modeOf(path))) ::shutdown(listener, SHUT_RDWR);
  server.join();
  ::close(listener);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(S_ISSOCK(modeOf(path))) << "the socket was replaced";
  EXPECT_EQ(got, pointsOnStdout());
}

// A character device made in the temporary folder (as root; skipped where mknod is not allowed).
bool makeDevice(const fs::path& path, unsigned major, unsigned minor) {
  return ::mknod(path.c_str(), S_IFCHR | 0666, makedev(major, minor)) == 0;
}

TEST(AtomicWrite, WritesIntoADeviceInsteadOfReplacingIt) {
  TempDir dir;
  // Linux's null device is character device 1:3; this node is our own copy of it.
  if (!makeDevice(dir / "null.ply", 1, 3) || !makeDevice(dir / "null.csv", 1, 3))
    GTEST_SKIP() << "cannot make device nodes here: " << std::strerror(errno);
  const auto points = knitsim("points -o " + shellQuoted(dir / "null.csv"));
  EXPECT_EQ(points.exitCode, 0) << points.err;
  const auto mesh = knitsim("export " + shellQuoted(dir / "null.ply") + " -m 2 -n 2");
  EXPECT_EQ(mesh.exitCode, 0) << mesh.err;
  EXPECT_TRUE(S_ISCHR(modeOf(dir / "null.csv"))) << "the device was replaced by a file";
  EXPECT_TRUE(S_ISCHR(modeOf(dir / "null.ply"))) << "the device was replaced by a file";
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"null.csv", "null.ply"}));

  AtomicFileWriter writer(dir / "null.csv");
  EXPECT_TRUE(writer.writesInPlace());
  EXPECT_TRUE(writer.temporaryPath().empty());
  writer.stream() << "discarded\n";
  writer.commit();
}

// --- Full disks -----------------------------------------------------------------------------------

TEST(AtomicWrite, FullDeviceNamesThePathAndTheReason) {
  TempDir dir;
  // Linux's full device (1:7): every write fails with ENOSPC, as on a full disk.
  if (!makeDevice(dir / "full.ply", 1, 7))
    GTEST_SKIP() << "cannot make device nodes here: " << std::strerror(errno);
  const auto r = knitsim("export " + shellQuoted(dir / "full.ply") + " -m 4 -n 4");
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find(std::strerror(ENOSPC)), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((dir / "full.ply").string()), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(S_ISCHR(modeOf(dir / "full.ply")));

  AtomicFileWriter writer(dir / "full.ply");
  try {
    writer.stream() << std::string(1 << 17, 'x');
    writer.commit();
    ADD_FAILURE() << "writing to a full device did not throw";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOSPC)), std::string::npos) << e.what();
  }
}

TEST(AtomicWrite, FileSizeLimitNamesThePathAndTheReasonAndLeavesNothing) {
  // A regular file that cannot grow (ulimit -f, EFBIG): the same path as a full disk.
  TempDir dir;
  for (const char* name : {"f.ply", "f.glb", "f.gltf", "f.obj", "f.stl"}) {
    const fs::path path = dir / name;
    const auto r = test::runCommand("ulimit -f 16 && trap '' XFSZ && exec " + shellQuoted(exe()) +
                                    " export " + shellQuoted(path) + " -m 12 -n 12");
    EXPECT_EQ(r.exitCode, 1) << name << ": " << r.err;
    EXPECT_NE(r.err.find(std::strerror(EFBIG)), std::string::npos) << name << ": " << r.err;
    EXPECT_NE(r.err.find(path.string()), std::string::npos) << name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_TRUE(dir.entries().empty()) << *dir.entries().begin();
}

// --- Names ---------------------------------------------------------------------------------------

TEST(AtomicWrite, NamesUpToTheLongestTheFileSystemAllows) {
  TempDir dir;
  const long nameMax = ::pathconf(dir.path().c_str(), _PC_NAME_MAX);
  ASSERT_GE(nameMax, 255);
  for (const std::size_t length : {std::size_t{200}, std::size_t{243}, std::size_t{244}, std::size_t{250}, std::size_t{255}}) {
    const std::string name = std::string(length - 4, 'n') + ".csv";
    writeText(dir / name, "x\n");
    EXPECT_EQ(test::readFile(dir / name), "x\n") << length;
    fs::remove(dir / name);
  }
  // Meshes, the OBJ with its MTL beside it.
  for (const char* ext : {".ply", ".obj"}) {
    const std::string name = std::string(255 - 4, 'm') + ext;
    const auto r = knitsim("export " + shellQuoted(dir / name) + " -m 2 -n 2 --sides 6");
    EXPECT_EQ(r.exitCode, 0) << ext << ": " << r.err;
    EXPECT_GT(fs::file_size(dir / name), 100u) << ext;
  }
  const std::set<std::string> left = dir.entries();
  EXPECT_EQ(left.size(), 3u);  // the PLY, the OBJ and one MTL
  for (const std::string& name : left) EXPECT_LE(name.size(), 255u);
}

// --- Signals -------------------------------------------------------------------------------------

TEST(AtomicWrite, SigintAndSigtermRemoveTheTemporaryFile) {
  for (const int sig : {SIGTERM, SIGINT}) {
    TempDir dir;
    TempDir logs;
    // Large enough that it is still writing when the signal comes.
    const pid_t pid = spawn({"export", (dir / "big.ply").string(), "-m", "400", "-n", "400"},
                            logs / "out.txt", logs / "err.txt");
    bool sawTemporary = false;
    for (const auto end = std::chrono::steady_clock::now() + 60s;
         !sawTemporary && std::chrono::steady_clock::now() < end;) {
      for (const std::string& name : dir.entries())
        if (name.rfind(".big.ply.tmp-", 0) == 0) sawTemporary = true;
      if (!sawTemporary) std::this_thread::sleep_for(1ms);
    }
    ASSERT_TRUE(sawTemporary) << "no temporary file appeared";
    std::this_thread::sleep_for(50ms);  // into the sweep and the writing
    ::kill(pid, sig);
    const int status = waitFor(pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig)
        << "signal " << sig << ": status " << status << " " << test::readFile(logs / "err.txt");
    EXPECT_TRUE(dir.entries().empty()) << "signal " << sig << " left " << *dir.entries().begin();
  }
}

// --- What the system calls show ------------------------------------------------------------------

TEST(AtomicWrite, TemporaryIsExclusiveAndSyncedBeforeAndAfterTheRename) {
  if (test::runCommand("strace -o /dev/null true").exitCode != 0)
    GTEST_SKIP() << "strace cannot run here";
  TempDir dir;
  const fs::path log = dir / "trace.txt";
  const fs::path out = dir / "p.csv";
  // LeakSanitizer cannot run under ptrace (the sanitizer preset): leaks are not this test's subject.
  const auto r = test::runCommand("ASAN_OPTIONS=detect_leaks=0 strace -f -o " + shellQuoted(log) +
                                  " -e trace=openat,open,fsync,fdatasync,rename,renameat,renameat2 " +
                                  shellQuoted(exe()) + " points -o " + shellQuoted(out));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::ifstream in(log);
  std::string line;
  std::vector<std::string> calls;
  while (std::getline(in, line))
    if (line.find(".p.csv.tmp-") != std::string::npos || line.find("fsync") != std::string::npos ||
        line.find("O_DIRECTORY") != std::string::npos)
      calls.push_back(line);
  std::string all;
  for (const std::string& c : calls) all += c + "\n";
  std::size_t open = std::string::npos, fileSync = std::string::npos, rename = std::string::npos,
              folderSync = std::string::npos;
  for (std::size_t k = 0; k < calls.size(); ++k) {
    const std::string& c = calls[k];
    if (open == std::string::npos && c.find("open") != std::string::npos &&
        c.find(".p.csv.tmp-") != std::string::npos) {
      open = k;
      EXPECT_NE(c.find("O_EXCL"), std::string::npos) << c;
      EXPECT_NE(c.find("O_CREAT"), std::string::npos) << c;
    }
    if (open != std::string::npos && fileSync == std::string::npos && rename == std::string::npos &&
        c.find("fsync") != std::string::npos)
      fileSync = k;
    if (c.find("rename") != std::string::npos) rename = k;
    if (rename != std::string::npos && k > rename && c.find("fsync") != std::string::npos)
      folderSync = k;
  }
  EXPECT_NE(open, std::string::npos) << all;
  EXPECT_NE(fileSync, std::string::npos) << "no fsync of the file before the rename\n" << all;
  EXPECT_NE(rename, std::string::npos) << all;
  EXPECT_NE(folderSync, std::string::npos) << "no fsync of the folder after the rename\n" << all;
}

// --- OBJ and MTL ----------------------------------------------------------------------------------

// The MTL file an OBJ names, and whether it defines every material the OBJ uses.
struct ObjCheck {
  std::string mtlName;
  bool mtlExists = false;
  std::set<std::string> missing;  // used but not defined
};

ObjCheck checkObj(const fs::path& obj) {
  ObjCheck c;
  std::istringstream lines(test::readFile(obj));
  std::set<std::string> used;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("mtllib ", 0) == 0) c.mtlName = line.substr(7);
    if (line.rfind("usemtl ", 0) == 0) used.insert(line.substr(7));
  }
  std::ifstream mtlFile(obj.parent_path() / c.mtlName);
  c.mtlExists = !c.mtlName.empty() && mtlFile.good();
  std::set<std::string> defined;
  for (std::string line; std::getline(mtlFile, line);)
    if (line.rfind("newmtl ", 0) == 0) defined.insert(line.substr(7));
  for (const std::string& u : used)
    if (defined.count(u) == 0) c.missing.insert(u);
  return c;
}

TEST(ObjAndMtl, ConcurrentWritersNeverLeaveAMismatchedPair) {
  TempDir dir;
  const fs::path obj = dir / "f.obj";
  constexpr int kRounds = 20;
  constexpr int kWriters = 8;
  int mismatched = 0;
  for (int round = 0; round < kRounds; ++round) {
    std::vector<pid_t> writers;
    for (int k = 0; k < kWriters; ++k) {
      char colour[16];
      std::snprintf(colour, sizeof colour, "#%02x%02x%02x", 16 * k, 255 - 16 * round % 256, 40);
      writers.push_back(spawn({"export", obj.string(), "-m", "2", "-n", "2", "--samples-per-loop",
                               "8", "--sides", "6", "--colors", colour},
                              dir / ("out" + std::to_string(k)), dir / ("err" + std::to_string(k))));
    }
    for (const pid_t p : writers) {
      const int status = waitFor(p);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "round " << round;
    }
    const ObjCheck c = checkObj(obj);
    if (!c.mtlExists || !c.missing.empty()) ++mismatched;
    EXPECT_TRUE(c.mtlExists) << "round " << round << ": " << c.mtlName << " is missing";
    EXPECT_TRUE(c.missing.empty()) << "round " << round << ": " << c.mtlName << " lacks "
                                   << *c.missing.begin();
    // The last OBJ's MTL is the only one left.
    int mtls = 0;
    for (const std::string& name : dir.entries())
      if (name.size() > 4 && name.compare(name.size() - 4, 4, ".mtl") == 0) ++mtls;
    EXPECT_EQ(mtls, 1) << "round " << round;
  }
  EXPECT_EQ(mismatched, 0) << "of " << kRounds << " rounds";
}

// A reader that opens the OBJ and then its MTL while writers replace them finds the MTL it names
// with that OBJ's materials, or (when it was too slow) no MTL at all; never another one.
TEST(ObjAndMtl, AReaderNeverSeesAnotherMtl) {
  TempDir dir;
  const fs::path obj = dir / "f.obj";
  FabricSpec spec;
  spec.courses = 2;
  spec.wales = 2;
  SweepOptions sweep;
  sweep.samplesPerLoop = 8;
  sweep.sides = 6;
  exportFabric(Fabric(spec), sweep, obj);
  std::atomic<bool> done{false};
  std::vector<std::thread> writers;
  for (int k = 0; k < 4; ++k)
    writers.emplace_back([&, k] {
      for (int n = 0; n < 25; ++n) {
        FabricSpec s = spec;
        s.courseColors = {Rgb{static_cast<float>(k) / 4.0F, static_cast<float>(n) / 25.0F, 0.5F}};
        exportFabric(Fabric(s), sweep, obj);
      }
    });
  int reads = 0;
  int wrong = 0;
  std::string example;
  std::thread reader([&] {
    while (!done.load()) {
      const ObjCheck c = checkObj(obj);
      ++reads;
      if (c.mtlExists && !c.missing.empty()) {
        ++wrong;
        example = c.mtlName + " lacks " + *c.missing.begin();
      }
    }
  });
  for (std::thread& t : writers) t.join();
  done = true;
  reader.join();
  EXPECT_EQ(wrong, 0) << "of " << reads << " reads, e.g. " << example;
  const ObjCheck last = checkObj(obj);
  EXPECT_TRUE(last.mtlExists && last.missing.empty()) << last.mtlName;
}

}  // namespace
}  // namespace knitsim
