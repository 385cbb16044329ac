// The `ffsi` executable end to end, against a private source tree of cases and fake solvers
// (shell scripts standing in for ffsi-fluid / ffsi-shell), so the driver's contract is tested
// without any physics: exit status, messages, forwarded options, summary.json.
#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ffsi/case.pb.h"
#include "ffsi/io/json.hpp"
#include "ffsi/options.pb.h"

namespace fs = std::filesystem;

namespace {

namespace pb = google::protobuf;

// Fills every required field (recursively) with a value its options admit, so the fake cases
// stay valid whatever the fluid component's schema requires (the driver only parses the case).
void fill_required(pb::Message* m) {
  const pb::Reflection* r = m->GetReflection();
  const pb::Descriptor* d = m->GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    if (!f->is_required()) continue;
    const auto& o = f->options();
    double v = o.HasExtension(ffsi::casefile::min)  ? o.GetExtension(ffsi::casefile::min)
               : o.HasExtension(ffsi::casefile::gt) ? o.GetExtension(ffsi::casefile::gt) + 1
                                                    : 1;
    if (o.HasExtension(ffsi::casefile::max)) v = std::min(v, o.GetExtension(ffsi::casefile::max));
    switch (f->cpp_type()) {
      case pb::FieldDescriptor::CPPTYPE_MESSAGE:
        fill_required(r->MutableMessage(m, f));
        break;
      case pb::FieldDescriptor::CPPTYPE_DOUBLE:
        r->SetDouble(m, f, v);
        break;
      case pb::FieldDescriptor::CPPTYPE_FLOAT:
        r->SetFloat(m, f, float(v));
        break;
      case pb::FieldDescriptor::CPPTYPE_INT32:
        r->SetInt32(m, f, int32_t(v));
        break;
      case pb::FieldDescriptor::CPPTYPE_INT64:
        r->SetInt64(m, f, int64_t(v));
        break;
      case pb::FieldDescriptor::CPPTYPE_UINT32:
        r->SetUInt32(m, f, uint32_t(v));
        break;
      case pb::FieldDescriptor::CPPTYPE_UINT64:
        r->SetUInt64(m, f, uint64_t(v));
        break;
      case pb::FieldDescriptor::CPPTYPE_BOOL:
        r->SetBool(m, f, true);
        break;
      case pb::FieldDescriptor::CPPTYPE_STRING:
        r->SetString(m, f, "x");
        break;
      case pb::FieldDescriptor::CPPTYPE_ENUM:
        r->SetEnum(m, f, f->enum_type()->value(0));
        break;
    }
  }
}

// "fluid { ... }" with the fluid section's required fields.
std::string fluid_block() {
  ffsi::casefile::Case c;
  fill_required(c.mutable_fluid());
  std::string text;
  pb::TextFormat::Printer p;
  p.SetSingleLineMode(true);
  p.PrintToString(c, &text);
  return text;
}

struct Result {
  int status;
  std::string output;
};

class DriverCli : public ::testing::Test {
 protected:
  fs::path root, src, bin, out;
  std::string ffsi;

  void SetUp() override {
    ffsi = FFSI_EXE;  // the driver under test, from the build (see CMakeLists.txt)
    root = fs::temp_directory_path() /
           ("ffsi_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root);
    src = root / "src";
    bin = root / "bin";
    out = root / "out";
    fs::create_directories(src / "cases/validation");
    fs::create_directories(bin);
    // Fake fluid solver: records its arguments, writes metrics from $FAKE_METRICS, exits with
    // $FAKE_EXIT.
    write(bin / "ffsi-fluid",
          "#!/bin/sh\nout=\"\"\nfor a in \"$@\"; do [ \"$prev\" = --out ] && out=\"$a\"; "
          "prev=\"$a\"; "
          "done\n"
          "[ \"$1\" != \"\" ] && [ \"$2\" = --check ] && { echo 'h = 0.01 m'; exit 0; }\n"
          "echo \"$@\" > \"$out/args.txt\"\n"
          "[ -n \"$FAKE_METRICS\" ] && printf '%s' \"$FAKE_METRICS\" > \"$out/metrics.json\"\n"
          "exit ${FAKE_EXIT:-0}\n");
    ::chmod((bin / "ffsi-fluid").c_str(), 0755);
    write(
        src / "cases/validation/fake.case",
        "name: \"fake\"\nresolution: 40\n" + fluid_block() +
            "\nvalidation {\n  metric { name: \"err\" tolerance: 0.01 }\n  ci_resolution: 8\n}\n");
  }
  void TearDown() override { fs::remove_all(root); }

  static void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

  Result ffsi_cmd(const std::string& args, const std::string& env = "") {
    std::string cmd = "FFSI_SOURCE_DIR='" + src.string() + "' FFSI_SOLVER_DIR='" + bin.string() +
                      "' " + env + " '" + ffsi + "' " + args + " 2>&1";
    Result r{-1, ""};
    FILE* p = ::popen(cmd.c_str(), "r");
    char buf[512];
    while (size_t n = std::fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
    int st = ::pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
  }
  std::string validate(const std::string& extra = "") {
    return "validate fake --out '" + out.string() + "' " + extra;
  }
};

}  // namespace

TEST_F(DriverCli, UnknownCaseNameFails) {
  auto r = ffsi_cmd("validate nosuchcase");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("no validation case 'nosuchcase'"), std::string::npos) << r.output;
}

TEST_F(DriverCli, MalformedCaseFailsWithFileAndLine) {
  write(src / "cases/validation/bad.case", "name: \"bad\"\n" + fluid_block() + "\ndimension: 7\n");
  auto r = ffsi_cmd("validate bad");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("bad.case:3:1: dimension"), std::string::npos) << r.output;
  r = ffsi_cmd("check '" + (src / "cases/validation/bad.case").string() + "'");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("bad.case:3:1: dimension"), std::string::npos) << r.output;
}

TEST_F(DriverCli, PassingRunWritesSummaryAndForwardsOptions) {
  auto r = ffsi_cmd(validate("--ci --backend cuda --resolution 12"),
                    "FAKE_METRICS='{\"metrics\": {\"err\": 0.005, \"extra\": 2}}'");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("PASS: fake (backend cuda,"), std::string::npos) << r.output;
  std::ifstream args(out / "args.txt");
  std::string line;
  std::getline(args, line);
  EXPECT_NE(line.find("fake.case --out"), std::string::npos) << line;
  EXPECT_NE(line.find("--backend cuda --resolution 12 --ci"), std::string::npos) << line;
  auto s = ffsi::io::read_json_file((out / "summary.json").string());
  EXPECT_TRUE(s.get("pass").as_bool());
  EXPECT_EQ(s.get("backend").as_string(), "cuda");
  EXPECT_EQ(s.get("resolution").as_number(), 12);  // --resolution wins over ci_resolution
  EXPECT_EQ(s.get("metrics").get("err").as_number(), 0.005);
  EXPECT_EQ(s.get("tolerances").get("err").as_number(), 0.01);
  EXPECT_GE(s.get("wall_seconds").as_number(), 0);
}

TEST_F(DriverCli, CiResolutionUsedWithoutOverride) {
  auto r = ffsi_cmd(validate("--ci"), "FAKE_METRICS='{\"metrics\": {\"err\": 0}}'");
  EXPECT_EQ(r.status, 0) << r.output;
  auto s = ffsi::io::read_json_file((out / "summary.json").string());
  EXPECT_EQ(s.get("resolution").as_number(), 8);
}

TEST_F(DriverCli, FailingMetricMissingMetricCrashAndStaleMetricsAllFail) {
  auto r = ffsi_cmd(validate(), "FAKE_METRICS='{\"metrics\": {\"err\": 0.02}}'");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("FAIL"), std::string::npos) << r.output;
  r = ffsi_cmd(validate(), "FAKE_METRICS='{\"metrics\": {\"other\": 0}}'");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("MISSING"), std::string::npos) << r.output;
  r = ffsi_cmd(validate(), "FAKE_METRICS='{\"metrics\": {\"err\": 0}}' FAKE_EXIT=3");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("exited with status 3"), std::string::npos) << r.output;
  // A good metrics.json left by a previous run must not make a silent solver pass.
  write(out / "metrics.json", "{\"metrics\": {\"err\": 0}}");
  r = ffsi_cmd(validate());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("wrote no"), std::string::npos) << r.output;
  auto s = ffsi::io::read_json_file((out / "summary.json").string());
  EXPECT_FALSE(s.get("pass").as_bool());
}

TEST_F(DriverCli, KnownFailureIsReportedAndOnlyExcusedOnRequest) {
  write(src / "cases/validation/fake.case",
        "name: \"fake\"\nresolution: 40\n" + fluid_block() +
            "\nvalidation {\n  metric { name: \"err\" tolerance: 0.01 }\n  ci_resolution: 8\n"
            "  known_failure: \"err is 2% at this resolution\"\n}\n");
  const std::string failing = "FAKE_METRICS='{\"metrics\": {\"err\": 0.02}}'";
  // Without the flag a known failure is still a failure.
  auto r = ffsi_cmd(validate(), failing);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("FAIL: fake"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("known failure: err is 2%"), std::string::npos) << r.output;
  // With it: the comparison is unchanged (FAIL printed, pass false), only the exit status is 0.
  r = ffsi_cmd(validate("--allow-known-failure"), failing);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("FAIL: fake"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("KNOWN FAILURE"), std::string::npos) << r.output;
  auto s = ffsi::io::read_json_file((out / "summary.json").string());
  EXPECT_FALSE(s.get("pass").as_bool());
  EXPECT_EQ(s.get("known_failure").as_string(), "err is 2% at this resolution");
  // A crashing solver is never excused.
  r = ffsi_cmd(validate("--allow-known-failure"), failing + " FAKE_EXIT=3");
  EXPECT_EQ(r.status, 1) << r.output;
  // A case that passes says the field can go.
  r = ffsi_cmd(validate("--allow-known-failure"), "FAKE_METRICS='{\"metrics\": {\"err\": 0}}'");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("remove its validation.known_failure"), std::string::npos) << r.output;
}

// ci_known_failure excuses the CI size only: the full run of the same case is held to its
// tolerances, and --ci without --allow-known-failure still fails.
TEST_F(DriverCli, CiKnownFailureExcusesOnlyTheCiSize) {
  write(src / "cases/validation/fake.case",
        "name: \"fake\"\nresolution: 40\n" + fluid_block() +
            "\nvalidation {\n  metric { name: \"err\" tolerance: 0.01 }\n  ci_resolution: 8\n"
            "  ci_known_failure: \"too short to develop\"\n}\n");
  const std::string failing = "FAKE_METRICS='{\"metrics\": {\"err\": 0.02}}'";
  auto r = ffsi_cmd(validate("--ci --allow-known-failure"), failing);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("KNOWN FAILURE (allowed by --allow-known-failure): too short"),
            std::string::npos)
      << r.output;
  auto s = ffsi::io::read_json_file((out / "summary.json").string());
  EXPECT_FALSE(s.get("pass").as_bool());
  r = ffsi_cmd(validate("--ci"), failing);
  EXPECT_EQ(r.status, 1) << r.output;
  // The full size is not excused, with or without the flag.
  r = ffsi_cmd(validate("--allow-known-failure"), failing);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_EQ(r.output.find("KNOWN FAILURE"), std::string::npos) << r.output;
  r = ffsi_cmd(validate("--ci --allow-known-failure"),
               "FAKE_METRICS='{\"metrics\": {\"err\": 0}}'");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("remove its validation.ci_known_failure"), std::string::npos) << r.output;
}

TEST_F(DriverCli, MissingSolverExecutableFails) {
  fs::remove(bin / "ffsi-fluid");
  auto r = ffsi_cmd(validate());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("not found"), std::string::npos) << r.output;
}

TEST_F(DriverCli, ListAndCheck) {
  write(src / "cases/validation/zz_bad.case", "name: \"zz\"\nbogus: 1\n");
  auto r = ffsi_cmd("validate --list");
  EXPECT_EQ(r.status, 1);  // one case is invalid
  EXPECT_NE(r.output.find("fake"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("zz_bad.case:2:"), std::string::npos) << r.output;
  r = ffsi_cmd("check '" + (src / "cases/validation/fake.case").string() + "' --resolution 20");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("resolution: 20"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("h = 0.01 m"), std::string::npos) << r.output;  // solver's --check
}

TEST_F(DriverCli, CaseWithoutMetricsIsRejected) {
  write(src / "cases/validation/empty.case", "name: \"e\"\n" + fluid_block() + "\n");
  auto r = ffsi_cmd("validate empty");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("empty.case:1:1: validation: a validation case needs"), std::string::npos)
      << r.output;
}
