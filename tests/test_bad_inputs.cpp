// Bad input never crashes, hangs, lies or loses output. The corpus is tests/bad/:
// tests/bad/manifest.json lists each case, the command it runs and what must come of it.
// Every case runs the real `sawopt` command (SAWOPT_CLI) under `timeout`, from a scratch copy
// of the corpus (plus problems/), where the cases that cannot be committed are made at run
// time: a missing file, a directory in place of a file, a file over the size limit, an
// output path that cannot be written. Then every command is run on every bad problem.
// Last, the inputs that broke the fuzzers' checks (tests/fuzz-regressions/) replay through the
// fuzzers' own checks (fuzz/harness.hpp).

#include <doctest/doctest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "test_files.hpp"

#include "../fuzz/harness.hpp"
#include "../fuzz/library_harness.hpp"
#include "../fuzz/spatial_harness.hpp"
#include "sawopt/problem_io.hpp"

#ifndef SAWOPT_SOURCE_DIR
#define SAWOPT_SOURCE_DIR "."
#endif

namespace {

using sawopt::test::read_text;

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kSource = SAWOPT_SOURCE_DIR;
const fs::path kCorpus = kSource / "tests" / "bad";
constexpr int kTimeoutSeconds = 20;

// A scratch copy of the corpus and of problems/, made once per test process and removed at
// exit; the cases generated at run time live only there.
const fs::path& scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("sawopt-test-bad-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    fs::copy(kCorpus, d, fs::copy_options::recursive);
    fs::copy(kSource / "problems", d / "problems", fs::copy_options::recursive);
    return d;
  }();
  static const struct Cleanup {
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup;
  (void)cleanup;
  return dir;
}

using Run = sawopt::test::CliRun;

// The command under `timeout`, from the scratch copy; a crash is the caller's to judge.
Run run(const std::vector<std::string>& args) {
  return sawopt::test::run_cli_unchecked(
      args, scratch(), "timeout -k 5 " + std::to_string(kTimeoutSeconds) + " ");
}

std::string describe(const std::vector<std::string>& args) {
  std::string s = "sawopt";
  for (const auto& a : args) s += " " + a;
  return s;
}

// Never a crash (a signal, or the shell's 128 + signal), never a hang (timeout's 124).
void check_no_crash_no_hang(const Run& r) {
  CHECK(r.status != -1);
  CHECK(r.code >= 0);
  CHECK(r.code != 124);        // timed out
  CHECK(r.code != 134);        // SIGABRT
  CHECK(r.code != 137);        // SIGKILL (after the timeout)
  CHECK(r.code != 139);        // SIGSEGV
  CHECK(r.code < 128);
}

bool all_finite(const json& v) {
  if (v.is_number_float()) return std::isfinite(v.get<double>());
  if (v.is_array() || v.is_object()) {
    for (const auto& e : v) {
      if (!all_finite(e)) return false;
    }
  }
  return true;
}

// stdout is empty, or one JSON document without NaN or infinity (which JSON cannot hold;
// nlohmann would have written null, or the text would not parse).
void check_stdout(const Run& r) {
  if (r.code != 0) {
    CHECK_MESSAGE(r.out.empty(), "a failed command wrote to stdout: " << r.out.substr(0, 200));
    return;
  }
  if (r.out.empty()) return;
  json doc;
  REQUIRE_NOTHROW(doc = json::parse(r.out));
  CHECK(all_finite(doc));
  for (const char* word : {"NaN", "nan", "Infinity", "inf"}) {
    const std::string token = std::string(": ") + word;
    CHECK_MESSAGE(r.out.find(token + ",") == std::string::npos, word);
    CHECK_MESSAGE(r.out.find(token + "\n") == std::string::npos, word);
  }
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The file that a case's message must name: the problem, the posture or the output.
std::string blamed_file(const json& c) {
  const std::string blame = c.value("blame", "file");
  if (blame == "posture") return c.at("posture").get<std::string>();
  if (blame == "output") return c.at("output").get<std::string>();
  return c.at("file").get<std::string>();
}

std::vector<std::string> args_of(const json& c) {
  std::vector<std::string> args = {c.at("command").get<std::string>(), c.at("file").get<std::string>()};
  if (c.contains("posture")) {
    args.push_back("--posture");
    args.push_back(c.at("posture").get<std::string>());
  }
  if (c.contains("output")) {
    args.push_back("-o");
    args.push_back(c.at("output").get<std::string>());
  }
  for (const auto& a : c.value("args", json::array())) args.push_back(a.get<std::string>());
  return args;
}

// The cases that cannot be committed, made in the scratch copy.
void generate(const json& c) {
  const std::string what = c.value("generate", "");
  if (what.empty()) return;
  const char* key = what == "output-directory"          ? "output"
                    : c.value("blame", "file") == "posture" ? "posture"
                                                            : "file";
  const fs::path target = scratch() / c.at(key).get<std::string>();
  if (what == "missing") {
    fs::remove_all(target);
  } else if (what == "directory" || what == "output-directory") {
    fs::create_directories(target);
  } else if (what == "big") {
    // A good problem, padded with spaces to one byte over the limit: refused for its size
    // alone, before it is read.
    std::string text = read_text(kSource / "problems" / "paper-single-arm.json");
    REQUIRE(text.size() < sawopt::kMaxInputFileBytes);
    text.resize(sawopt::kMaxInputFileBytes + 1, ' ');
    std::ofstream(target, std::ios::binary) << text;
    REQUIRE(fs::file_size(target) == sawopt::kMaxInputFileBytes + 1);
  } else {
    FAIL("unknown generate: " << what);
  }
}

std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

const json& manifest() {
  static const json m = json::parse(read_text(kCorpus / "manifest.json"));
  return m;
}

}  // namespace

TEST_CASE("bad inputs: the manifest covers the corpus") {
  const json& cases = manifest().at("cases");
  CHECK(cases.size() >= 40);
  std::set<std::string> listed;
  for (const json& c : cases) {
    listed.insert(c.at("file").get<std::string>());
    if (c.contains("posture")) listed.insert(c.at("posture").get<std::string>());
    const std::string command = c.at("command");
    CHECK_MESSAGE((command == "validate" || command == "evaluate" || command == "solve" ||
                   command == "map" || command == "plot"),
                  command);
  }
  // Every committed input is exercised by some case.
  for (const auto& e : fs::directory_iterator(kCorpus)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".json" || name == "manifest.json") continue;
    CHECK_MESSAGE(listed.count(name) == 1, name << " is in tests/bad/ but in no case");
  }
}

TEST_CASE("bad inputs: every case of the manifest") {
  const json& cases = manifest().at("cases");
  for (const json& c : cases) {
    const std::vector<std::string> args = args_of(c);
    CAPTURE(describe(args));
    generate(c);
    const fs::path out_dir = c.contains("output")
                                 ? (scratch() / c.at("output").get<std::string>()).parent_path()
                                 : fs::path();
    const std::set<std::string> before = listing(out_dir);

    const Run r = run(args);
    CAPTURE(r.err);
    check_no_crash_no_hang(r);
    CHECK(r.code == c.at("exit").get<int>());
    check_stdout(r);

    // The message names the file and the JSON path: "FILE: /json/pointer: message".
    const std::string file = blamed_file(c);
    const std::string path = c.at("path");
    const std::string expected = path.empty() ? file + ": " : file + ": " + path + ": ";
    if (r.code == 2) {
      const auto lines = lines_of(r.err);
      CHECK(!lines.empty());
      const bool named = std::any_of(lines.begin(), lines.end(), [&](const std::string& l) {
        return l.rfind(expected, 0) == 0;
      });
      CHECK_MESSAGE(named, "no line starts with \"" << expected << "\"");
      for (const auto& l : lines) CHECK_MESSAGE(l.rfind(file + ": ", 0) == 0, l);
    } else if (r.code != 0) {
      CHECK(r.err.find(file) != std::string::npos);
      if (!path.empty()) CHECK(r.err.find(path) != std::string::npos);
    }
    if (c.contains("message_contains")) {
      const std::string m = c.at("message_contains");
      CHECK_MESSAGE(r.err.find(m) != std::string::npos, "stderr lacks \"" << m << "\"");
    }
    // Nothing half-written: a failed command leaves the output's directory as it was.
    if (c.contains("output") && r.code != 0) CHECK(listing(out_dir) == before);
  }
}

TEST_CASE("bad inputs: every command refuses every bad problem alike") {
  // Does the command line have `plot`? (It is added with the figures.)
  const bool have_plot = run({"plot", "--help"}).code == 0;
  int n = 0;
  for (const json& c : manifest().at("cases")) {
    if (c.at("command") != "validate" || c.at("exit") != 2 || c.contains("generate")) continue;
    const std::string file = c.at("file");
    const Run reference = run({"validate", file});
    REQUIRE(reference.code == 2);
    std::vector<std::vector<std::string>> commands = {
        {"evaluate", file, "--posture", "problems/postures/paper-single-arm.json"},
        {"solve", file, "--points", "2"},
        {"map", file, "--grid", "2", "2"},
    };
    if (have_plot) {
      commands.push_back({"plot", "posture", file, "--posture",
                          "problems/postures/paper-single-arm.json", "-o", "never.svg"});
    }
    for (const auto& args : commands) {
      CAPTURE(describe(args));
      const Run r = run(args);
      check_no_crash_no_hang(r);
      CHECK(r.code == 2);
      CHECK(r.out.empty());
      CHECK(r.err == reference.err);  // the same lines, whichever command read the file
    }
    CHECK_FALSE(fs::exists(scratch() / "never.svg"));
    ++n;
  }
  CHECK(n >= 30);
}

TEST_CASE("bad inputs: every command on a bad posture, and on a good problem with bad options") {
  const bool have_plot = run({"plot", "--help"}).code == 0;
  for (const json& c : manifest().at("cases")) {
    if (c.at("command") != "evaluate" || !c.contains("posture") || c.value("blame", "") != "posture")
      continue;
    const std::string problem = c.at("file"), posture = c.at("posture");
    std::vector<std::vector<std::string>> commands = {
        {"evaluate", problem, "--posture", posture, "--geometry", "16"}};
    if (have_plot) commands.push_back({"plot", "posture", problem, "--posture", posture, "-o", "never.svg"});
    for (const auto& args : commands) {
      CAPTURE(describe(args));
      const Run r = run(args);
      check_no_crash_no_hang(r);
      CHECK(r.code == c.at("exit").get<int>());
      CHECK(r.out.empty());
      CHECK(r.err.find(posture + ": ") != std::string::npos);
    }
    CHECK_FALSE(fs::exists(scratch() / "never.svg"));
  }
  // Options the parser takes but the work must still survive: one grid point, many threads.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"map", "problems/paper-single-arm.json", "--grid", "1", "1", "--threads", "64"},
        std::vector<std::string>{"solve", "problems/paper-single-arm.json", "--points", "2", "--time-limit", "0.001"}}) {
    CAPTURE(describe(args));
    const Run r = run(args);
    check_no_crash_no_hang(r);
    CHECK(r.code == 0);
    check_stdout(r);
  }
}

TEST_CASE("bad inputs: the inputs the fuzzers once broke (tests/fuzz-regressions/)") {
  const fs::path root = kSource / "tests" / "fuzz-regressions";
  using Target = void (*)(const std::uint8_t*, std::size_t);
  const std::vector<std::pair<std::string, Target>> targets = {
      {"problem", sawopt::fuzz::problem_loader},
      {"posture", sawopt::fuzz::posture_loader},
      {"evaluate", sawopt::fuzz::evaluate_document},
      {"spatial", sawopt::fuzz::spatial_document},
      {"library", [](const std::uint8_t* data, std::size_t size) {
         (void)sawopt::fuzz::library_calls(data, size);
       }}};
  // Every file under root counts, whatever directory it sits in, so that an input saved
  // where no target replays it fails the comparison below instead of passing unread.
  int present = 0;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file() && e.path().filename().string().front() != '.' &&
        e.path().parent_path() != root) {
      ++present;
    }
  }
  int replayed = 0;
  for (const auto& [name, target] : targets) {
    if (!fs::is_directory(root / name)) continue;
    for (const auto& e : fs::directory_iterator(root / name)) {
      if (!e.is_regular_file() || e.path().filename().string().front() == '.') continue;
      CAPTURE(e.path().string());
      const std::string bytes = read_text(e.path());
      target(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());  // aborts on a bug
      ++replayed;
    }
  }
  MESSAGE(replayed << " fuzz regression inputs replayed");
  CHECK(replayed > 0);
  CHECK(replayed == present);
  // The seeds pass too (the fuzzers start from them), the version-2 ones also with their
  // postures, as fuzz/run.sh pairs them.
  int spatial_pairs = 0;
  for (const auto& e : fs::directory_iterator(kSource / "problems")) {
    if (e.path().extension() != ".json") continue;
    const std::string bytes = read_text(e.path());
    sawopt::fuzz::problem_loader(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    sawopt::fuzz::spatial_document(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    const fs::path posture = kSource / "problems" / "postures" / e.path().filename();
    if (bytes.find("\"version\": 2") != std::string::npos && fs::exists(posture)) {
      const std::string pair = "{\"problem\": " + bytes + ", \"posture\": " + read_text(posture) + "}";
      sawopt::fuzz::spatial_document(reinterpret_cast<const std::uint8_t*>(pair.data()), pair.size());
      ++spatial_pairs;
    }
  }
  CHECK(spatial_pairs >= 3);
}
