// One test per kind of bad input: each asserts the message names the file, the right line and
// the field, so a user can go straight to the mistake.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "ffsi/case/case_loader.hpp"

namespace fs = std::filesystem;
using ffsi::casefile::CaseError;
using ffsi::casefile::load_case;

namespace {

std::string write_case(const std::string& name, const std::string& text) {
  fs::path dir = fs::temp_directory_path() / ("ffsi_test_case_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

// Loads `text` expecting a CaseError; returns its message.
std::string error_of(const std::string& name, const std::string& text) {
  std::string path = write_case(name, text);
  try {
    load_case(path);
  } catch (const CaseError& e) {
    return e.what();
  }
  ADD_FAILURE() << name << ": loaded without error";
  return "";
}

void expect_located(const std::string& msg, const std::string& file, int line,
                    const std::string& field) {
  EXPECT_NE(msg.find(file + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find(field), std::string::npos) << msg;
}

const char* kGood = R"(name: "ok"
dimension: 2
resolution: 40
end_time: 1.5
gravity: [0, -9.81]
output { field_interval: 0.1 }
validation {
  metric { name: "err" tolerance: 0.01 }
  metric { name: "f" reference: 2 tolerance: 0.05 comparison: RELATIVE }
  ci_resolution: 10
}
)";

}  // namespace

TEST(CaseLoader, GoodCaseLoadsWithValues) {
  auto lc = load_case(write_case("good.case", kGood));
  EXPECT_EQ(lc.get().name(), "ok");
  EXPECT_EQ(lc.get().resolution(), 40);
  ASSERT_EQ(lc.get().validation().metric_size(), 2);
  EXPECT_EQ(lc.get().validation().metric(1).comparison(),
            ffsi::casefile::Validation::Metric::RELATIVE);
}

TEST(CaseLoader, MissingFileNamed) {
  try {
    load_case("/nonexistent/x.case");
    FAIL();
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.case"), std::string::npos);
  }
}

TEST(CaseLoader, SyntaxError) {
  auto msg = error_of("syntax.case", "name: \"a\"\noutput {\n  field_interval 0.1\n}\n");
  expect_located(msg, "syntax.case", 3, "output.field_interval");
}

TEST(CaseLoader, UnknownField) {
  auto msg = error_of("unknown.case", "name: \"a\"\noutput {\n  field_intervall: 0.1\n}\n");
  expect_located(msg, "unknown.case", 3, "output.field_intervall");
}

TEST(CaseLoader, WrongType) {
  auto msg = error_of("type.case", "name: \"a\"\n\ndimension: \"two\"\n");
  expect_located(msg, "type.case", 3, "dimension");
}

TEST(CaseLoader, UnknownEnumValueNamesTheFieldAfterANumber) {
  auto msg = error_of("enum.case",
                      "name: \"a\"\nvalidation {\n  metric { name: \"x\" tolerance: 1 }\n"
                      "  metric { name: \"y\" tolerance: 1 comparison: FOO }\n}\n");
  expect_located(msg, "enum.case", 4, "validation.metric[1].comparison");
}

TEST(CaseLoader, MissingRequiredTopLevel) {
  auto msg = error_of("noname.case", "dimension: 2\n");
  expect_located(msg, "noname.case", 1, "name");
  EXPECT_NE(msg.find("required"), std::string::npos) << msg;
}

TEST(CaseLoader, MissingRequiredNestedIsLocatedAtEnclosingMessage) {
  auto msg = error_of("nested.case",
                      "name: \"a\"\nvalidation {\n  metric { name: \"x\" tolerance: 1 }\n"
                      "  metric {\n    name: \"y\"\n  }\n}\n");
  expect_located(msg, "nested.case", 4, "validation.metric[1].tolerance");
}

TEST(CaseLoader, BelowMin) {
  auto msg = error_of("min.case", "name: \"a\"\noutput {\n  field_interval: -1\n}\n");
  expect_located(msg, "min.case", 3, "output.field_interval");
  EXPECT_NE(msg.find(">= 0"), std::string::npos) << msg;
}

TEST(CaseLoader, AboveMax) {
  auto msg = error_of("max.case", "name: \"a\"\ndimension: 4\n");
  expect_located(msg, "max.case", 2, "dimension");
  EXPECT_NE(msg.find("<= 3"), std::string::npos) << msg;
}

TEST(CaseLoader, NotGreaterThan) {
  auto msg = error_of("gt.case", "name: \"a\"\n# comment\nresolution: 0\n");
  expect_located(msg, "gt.case", 3, "resolution");
  EXPECT_NE(msg.find("> 0"), std::string::npos) << msg;
}

// Implicit coupling's settings: a tolerance, an iteration count or a filter out of range is
// refused with file, line and field before any process starts.
TEST(CaseLoader, CouplingIterationSettingsOutOfRange) {
  struct Bad {
    const char* field;
    const char* value;
    const char* says;
  };
  for (const Bad& b : {Bad{"tolerance", "0", "> 0"}, Bad{"tolerance", "0.9", "<= 0.5"},
                       Bad{"max_iterations", "1", ">= 2"}, Bad{"reuse_steps", "-1", ">= 0"},
                       Bad{"relaxation", "1.5", "<= 1"}, Bad{"filter", "0", "> 0"}}) {
    const std::string text = std::string("name: \"a\"\ncoupling {\n  iterations {\n    ") +
                             b.field + ": " + b.value + "\n  }\n}\n";
    auto msg = error_of("iter.case", text);
    expect_located(msg, "iter.case", 4, std::string("coupling.iterations.") + b.field);
    EXPECT_NE(msg.find(b.says), std::string::npos) << msg;
  }
}

TEST(CaseLoader, WrongCountFollowsDimension) {
  auto msg = error_of("count.case", "name: \"a\"\ndimension: 3\ngravity: [0, -9.81]\n");
  expect_located(msg, "count.case", 3, "gravity");
  EXPECT_NE(msg.find("needs 3 values"), std::string::npos) << msg;
  // Same list is fine in 2D.
  EXPECT_NO_THROW(load_case(write_case("count2.case", "name: \"a\"\ngravity: [0, -9.81]\n")));
}

TEST(CaseLoader, EveryProblemReportedOnItsOwnLine) {
  auto msg = error_of("many.case", "name: \"a\"\ndimension: 5\nresolution: -2\n");
  expect_located(msg, "many.case", 2, "dimension");
  expect_located(msg, "many.case", 3, "resolution");
}

TEST(CaseLoader, FailHelperLocatesRepeatedElement) {
  auto lc = load_case(write_case("good.case", kGood));
  const auto& v = lc.get().validation();
  try {
    lc.fail(v.metric(1), "reference", "must differ from metric[0]");
    FAIL();
  } catch (const CaseError& e) {
    expect_located(e.what(), "good.case", 9, "validation.metric[1].reference: must differ");
  }
  // A field left at its default is located at its enclosing message.
  EXPECT_NE(lc.locate(v.metric(0), "citation").find("good.case:8:"), std::string::npos);
  EXPECT_NE(lc.locate(lc.get(), "gravity", 1).find("good.case:5:"), std::string::npos);
}

TEST(CaseLoader, CiAndResolutionOverrides) {
  auto lc = load_case(write_case("good.case", kGood));
  lc.apply_ci();
  EXPECT_EQ(lc.get().resolution(), 10);
  EXPECT_EQ(lc.get().end_time(), 1.5);  // no ci_end_time given: unchanged
  lc.override_resolution(20);
  EXPECT_EQ(lc.get().resolution(), 20);
  EXPECT_THROW(lc.override_resolution(0), CaseError);
  EXPECT_THROW(lc.override_resolution(-3), CaseError);
}

TEST(CaseLoader, PrintResolvedShowsDefaultsUnitsAndDerived) {
  auto lc = load_case(write_case("good.case", kGood));
  auto text = ffsi::casefile::print_resolved(lc, {{"h", 0.0125, "m"}});
  EXPECT_NE(text.find("resolution: 40  # [1]"), std::string::npos) << text;
  EXPECT_NE(text.find("gravity: [0, -9.81]  # [m/s^2]"), std::string::npos) << text;
  EXPECT_NE(text.find("# series_interval: 0  # [s] default"), std::string::npos) << text;
  EXPECT_NE(text.find("h = 0.0125 m"), std::string::npos) << text;
}

// A restart may extend a run (a later end_time or max_steps) and change its checkpoint cadence:
// none of those is part of what the checkpoint must match; the physics is.
TEST(CaseLoader, RestartIdentityIgnoresTheEndAndTheCheckpointCadenceButNotThePhysics) {
  auto lc = load_case(write_case("good.case", kGood));
  const std::string base = ffsi::casefile::restart_identity(lc.get());
  ffsi::casefile::Case longer = lc.get();
  longer.set_end_time(30);
  longer.mutable_coupling()->set_max_steps(1000);
  longer.mutable_coupling()->set_checkpoint_every_seconds(60);
  longer.mutable_coupling()->set_checkpoint_every_steps(7);
  EXPECT_EQ(ffsi::casefile::restart_identity(longer), base);
  ffsi::casefile::Case other = lc.get();
  other.mutable_fluid()->set_cfl(0.125);
  EXPECT_NE(ffsi::casefile::restart_identity(other), base);
  ffsi::casefile::Case finer = lc.get();
  finer.set_resolution(41);
  EXPECT_NE(ffsi::casefile::restart_identity(finer), base);
}
