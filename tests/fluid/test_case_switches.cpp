// The study switches of fluid_case.proto through the real executable: allow_high_mach (a
// Ma 0.2 case is rejected without it, naming the field, and accepted with a warning),
// normal_flux_correction (off: the wall_gradient analysis's corrected error is the uncorrected
// one) and apply_gravity (off: the fluid feels no gravity; refused with a resistance term).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "exe_helpers.hpp"
#include "ffsi/io/json.hpp"

namespace {

using ffsi_test::run;
using ffsi_test::slurp;
const std::string kSrc = ffsi_test::source_dir();
const std::string kBin = ffsi_test::binary_dir();
const std::string kRuns = kBin + "/tests/fluid_runs/switches";

// The wall_gradient case with `extra` appended inside its fluid section.
std::string variant(const std::string& name, const std::string& extra) {
  std::filesystem::create_directories(kRuns);
  std::string text = slurp(kSrc + "/cases/validation/wall_gradient.case");
  const auto at = text.find("  analysis: WALL_GRADIENT");
  EXPECT_NE(at, std::string::npos);
  text.insert(at, extra);
  const std::string path = kRuns + "/" + name + ".case";
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST(CaseSwitches, HighMachNeedsTheFlag) {
  std::string out;
  const std::string plain = variant("mach02", "  sound_speed: 5\n");
  EXPECT_NE(run(kBin + "/bin/ffsi-fluid " + plain + " --check", out), 0);
  // FILE:LINE:COL: field: reason, the line of the sound_speed entry.
  EXPECT_NE(out.find("mach02.case:"), std::string::npos) << out;
  EXPECT_NE(out.find("sound_speed"), std::string::npos) << out;
  EXPECT_NE(out.find("allow_high_mach"), std::string::npos) << out;

  const std::string flagged =
      variant("mach02_allowed", "  sound_speed: 5\n  allow_high_mach: true\n");
  EXPECT_EQ(run(kBin + "/bin/ffsi-fluid " + flagged + " --check", out), 0) << out;
  EXPECT_NE(out.find("WARNING"), std::string::npos) << out;
  EXPECT_TRUE(std::regex_search(out, std::regex("mach +0\\.2 "))) << out;
  // The resolved case of a run records the flag and the Mach number it allowed.
  const std::string dir = kRuns + "/mach02_allowed";
  std::filesystem::remove_all(dir);
  run(kBin + "/bin/ffsi-fluid " + flagged + " --out " + dir, out);
  const std::string resolved = slurp(dir + "/case.resolved");
  EXPECT_NE(resolved.find("\n  allow_high_mach: true"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("mach = 0.2 "), std::string::npos) << resolved;

  // Beyond the hard limit the flag does not help.
  const std::string beyond = variant("mach06", "  sound_speed: 1.6\n  allow_high_mach: true\n");
  EXPECT_NE(run(kBin + "/bin/ffsi-fluid " + beyond + " --check", out), 0);
  EXPECT_NE(out.find("exceeds 0.5"), std::string::npos) << out;
}

TEST(CaseSwitches, NormalFluxOffLeavesThePlainSum) {
  double corrected[2], uncorrected[2];
  for (int on = 0; on < 2; ++on) {
    const std::string name = on ? "flux_on" : "flux_off";
    const std::string c = variant(name, on ? "" : "  normal_flux_correction: false\n");
    const std::string dir = kRuns + "/" + name;
    std::filesystem::remove_all(dir);
    std::string out;
    ASSERT_EQ(run(kBin + "/bin/ffsi-fluid " + c + " --out " + dir, out), 0) << out;
    const auto m = ffsi::io::read_json_file(dir + "/metrics.json").get("metrics");
    corrected[on] = m.get("max_rel_error_corrected").as_number();
    uncorrected[on] = m.get("max_rel_error_uncorrected").as_number();
  }
  EXPECT_LE(corrected[1], 0.01);
  EXPECT_EQ(corrected[0], uncorrected[0]);
  EXPECT_EQ(uncorrected[0], uncorrected[1]);
}

TEST(CaseSwitches, ApplyGravityFalseTakesGravityOffTheFluidOnly) {
  // The same case with top-level gravity; the fluid's --check prints the body force it applies.
  const auto with_gravity = [](const std::string& name, const std::string& extra) {
    const std::string path = variant(name, extra);
    const std::string text = "gravity: [0, -9.81]\n" + slurp(path);
    std::ofstream(path) << text;
    return path;
  };
  std::string out;
  ASSERT_EQ(run(kBin + "/bin/ffsi-fluid " + with_gravity("g_on", "") + " --check", out), 0) << out;
  EXPECT_TRUE(std::regex_search(out, std::regex("fluid_gravity +9\\.81 "))) << out;

  ASSERT_EQ(run(kBin + "/bin/ffsi-fluid " + with_gravity("g_off", "  apply_gravity: false\n") +
                    " --check",
                out),
            0)
      << out;
  EXPECT_EQ(out.find("fluid_gravity"), std::string::npos) << out;

  // Without the fluid's gravity the resistance term has nothing to balance: refused, naming
  // file, line and field.
  const std::string bad =
      with_gravity("g_off_resist", "  apply_gravity: false\n  resistance_velocity: 1\n");
  EXPECT_NE(run(kBin + "/bin/ffsi-fluid " + bad + " --check", out), 0);
  EXPECT_NE(out.find("g_off_resist.case:"), std::string::npos) << out;
  EXPECT_NE(out.find("fluid.apply_gravity"), std::string::npos) << out;
}

// acoustic_bulk_viscosity rides on the k-epsilon prepass: a laminar case naming it is refused
// with file, line and field; with the model it is accepted and recorded in the resolved case.
TEST(CaseSwitches, AcousticBulkViscosityNeedsTheTurbulenceModel) {
  std::string out;
  const std::string laminar = variant("bulk_laminar", "  acoustic_bulk_viscosity: 0.05\n");
  EXPECT_NE(run(kBin + "/bin/ffsi-fluid " + laminar + " --check", out), 0);
  EXPECT_NE(out.find("bulk_laminar.case:"), std::string::npos) << out;
  EXPECT_NE(out.find("acoustic_bulk_viscosity"), std::string::npos) << out;
  EXPECT_NE(out.find("turbulence"), std::string::npos) << out;
  const std::string turb = variant("bulk_kepsilon",
                                   "  acoustic_bulk_viscosity: 0.05\n  turbulence { model: "
                                   "K_EPSILON k0: 0.005 eps0: 0.0005 }\n");
  EXPECT_EQ(run(kBin + "/bin/ffsi-fluid " + turb + " --check", out), 0) << out;
  const std::string negative = variant("bulk_negative", "  acoustic_bulk_viscosity: -1\n");
  EXPECT_NE(run(kBin + "/bin/ffsi-fluid " + negative + " --check", out), 0);
  EXPECT_NE(out.find("acoustic_bulk_viscosity"), std::string::npos) << out;
}
