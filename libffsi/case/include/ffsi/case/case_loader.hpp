// Loading and validating case files.
//
//   auto loaded = ffsi::casefile::load_case("cases/validation/poiseuille.case");
//   const ffsi::casefile::Case& c = loaded.get();
//   if (c.fluid().wall_size() > 1 && walls_intersect(...))
//     loaded.fail(c.fluid(), "wall", "walls intersect wall[0]", 1);
//
// Every error (syntax, unknown field, wrong type, missing required field, out of range, wrong
// count, and the solvers' own semantic checks through fail()) is thrown as a CaseError whose
// what() reads `FILE:LINE:COL: path.to.field: reason` (1-based line and column), one line per
// problem, so the user can jump straight to it.
#pragma once

#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "ffsi/case.pb.h"

namespace ffsi::casefile {

class CaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A quantity a solver derives from the case (h, c, dt estimate, E from K_B, ...), printed by
// `ffsi check` beside the resolved parameters.
struct DerivedQuantity {
  std::string name;
  double value;
  std::string unit;
};

class LoadedCase {
 public:
  const Case& get() const { return *case_; }
  const std::string& path() const { return path_; }

  // The location of `field` (element `index` for repeated fields, -1 otherwise) of `msg`, which
  // must be `get()` or a sub-message of it, as "FILE:LINE:COL: path.to.field". A field that was
  // not written in the file (a default) is located at its enclosing message.
  std::string locate(const google::protobuf::Message& msg, const std::string& field,
                     int index = -1) const;

  // Throws CaseError("FILE:LINE:COL: path.to.field: reason"). For solvers' semantic checks.
  [[noreturn]] void fail(const google::protobuf::Message& msg, const std::string& field,
                         const std::string& reason, int index = -1) const;

  // Command-line overrides. `--ci` takes the validation block's ci_resolution and ci_end_time
  // (where given); `--resolution K` wins over both. Each is re-validated.
  void apply_ci();
  void override_resolution(double k);

 private:
  friend LoadedCase load_case_from_string(const std::string&, const std::string&);
  struct Node {
    std::string path;                                         // "fluid.wall[1]" ("" for the root)
    const google::protobuf::TextFormat::ParseInfoTree* tree;  // null where not in the file
    int line = -1, column = -1;  // 0-based location of the message's own field name
  };
  void index_messages(const google::protobuf::Message& msg, Node node);
  const Node* find(const google::protobuf::Message& msg) const;

  std::string path_;
  std::string text_;
  std::unique_ptr<Case> case_;
  std::unique_ptr<google::protobuf::TextFormat::ParseInfoTree> tree_;
  std::map<const google::protobuf::Message*, Node> nodes_;
};

// Reads and validates `path`. Throws CaseError on any problem, before any work starts.
LoadedCase load_case(const std::string& path);
// Same, for text already in memory; `name` is used as FILE in messages.
LoadedCase load_case_from_string(const std::string& text, const std::string& name);

// Generic checks driven by proto/ffsi/options.proto: `required`, (min), (max), (gt), (count)
// (0 = the case's dimension). Returns one located message per problem (empty: valid).
std::vector<std::string> validate(const LoadedCase& loaded);

// The resolved case: every field with the value the solvers will see, defaults marked, units
// from the (unit) options, then the derived quantities.
std::string print_resolved(const LoadedCase& loaded,
                           const std::vector<DerivedQuantity>& derived = {});

// What a restart must match: the case in text format without the settings a restart may change
// (end_time, coupling.max_steps and the checkpoint cadence: they decide when the run stops and
// when it writes, so a finished run is extended by restarting it with a later end; and
// coupling.iterations' tolerance, max_iterations and on_non_convergence: they decide only when
// a step's iterations end, not the state a checkpoint holds). Its hash is the checkpoint's
// case_hash, so a run stopped by a non-converging step can resume with other such settings.
std::string restart_identity(const Case& c);
// The identity checkpoints written before the end and the cadence could change carry (all but
// the iteration limits): a restart accepts either, so those runs still resume.
std::string restart_identity_v1(const Case& c);

}  // namespace ffsi::casefile
