// `ffsi check` output: the case as the solvers will see it, in the same text format (so it can
// be pasted back), with defaults marked and units from the schema.
#include <google/protobuf/text_format.h>

#include <sstream>

#include "ffsi/case/case_loader.hpp"
#include "ffsi/options.pb.h"

namespace ffsi::casefile {
namespace pb = google::protobuf;

namespace {

std::string value_text(const pb::Message& m, const pb::FieldDescriptor* fd, int i) {
  std::string s;
  pb::TextFormat::PrintFieldValueToString(m, fd, i, &s);
  return s;
}

std::string unit_note(const pb::FieldDescriptor* fd) {
  const auto& o = fd->options();
  return o.HasExtension(unit) ? "[" + o.GetExtension(unit) + "]" : "";
}

void print(const pb::Message& m, int depth, std::ostringstream& os) {
  const pb::Reflection* r = m.GetReflection();
  const pb::Descriptor* d = m.GetDescriptor();
  std::string pad(2 * depth, ' ');
  for (int f = 0; f < d->field_count(); ++f) {
    const pb::FieldDescriptor* fd = d->field(f);
    std::string u = unit_note(fd);
    bool msg = fd->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE;
    if (fd->is_repeated()) {
      int n = r->FieldSize(m, fd);
      if (msg) {
        for (int i = 0; i < n; ++i) {
          os << pad << fd->name() << " {\n";
          print(r->GetRepeatedMessage(m, fd, i), depth + 1, os);
          os << pad << "}\n";
        }
      } else if (n > 0) {
        os << pad << fd->name() << ": [";
        for (int i = 0; i < n; ++i) os << (i ? ", " : "") << value_text(m, fd, i);
        os << "]" << (u.empty() ? "" : "  # " + u) << "\n";
      }
    } else if (msg) {
      if (r->HasField(m, fd)) {
        os << pad << fd->name() << " {\n";
        print(r->GetMessage(m, fd), depth + 1, os);
        os << pad << "}\n";
      } else {
        os << pad << "# " << fd->name() << ": not given\n";
      }
    } else {
      bool set = r->HasField(m, fd);
      std::string note = u;
      if (!set)
        note += std::string(note.empty() ? "" : " ") +
                (fd->has_default_value() ? "default" : "not given");
      os << pad << (set ? "" : "# ") << fd->name() << ": " << value_text(m, fd, -1)
         << (note.empty() ? "" : "  # " + note) << "\n";
    }
  }
}

}  // namespace

namespace {
std::string text_without_iteration_limits(Case k) {
  if (k.coupling().has_iterations()) {
    auto* it = k.mutable_coupling()->mutable_iterations();
    it->clear_tolerance(), it->clear_max_iterations(), it->clear_on_non_convergence();
  }
  std::string text;
  google::protobuf::TextFormat::PrintToString(k, &text);
  return text;
}
}  // namespace

std::string restart_identity_v1(const Case& c) {
  return text_without_iteration_limits(c);
}

std::string restart_identity(const Case& c) {
  Case k = c;
  // When the run stops and how often it checkpoints decide nothing about the state a
  // checkpoint holds: a finished run is extended by restarting it with a later end_time (or a
  // larger max_steps), and the checkpoint cadence may change on the way.
  k.clear_end_time();
  k.mutable_coupling()->clear_max_steps();
  k.mutable_coupling()->clear_checkpoint_every_steps();
  k.mutable_coupling()->clear_checkpoint_every_seconds();
  return text_without_iteration_limits(k);
}

std::string print_resolved(const LoadedCase& loaded, const std::vector<DerivedQuantity>& derived) {
  std::ostringstream os;
  os << "# resolved case " << loaded.path() << "\n";
  print(loaded.get(), 0, os);
  if (!derived.empty()) {
    os << "# derived quantities\n";
    os.precision(8);
    for (const auto& q : derived)
      os << "#   " << q.name << " = " << q.value << (q.unit.empty() ? "" : " " + q.unit) << "\n";
  }
  return os.str();
}

}  // namespace ffsi::casefile
