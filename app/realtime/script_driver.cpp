#include "realtime/script_driver.h"

namespace app::rt {

DriverStatus ScriptDriver::Prepare(sim::World& world, int64_t, sim::StepInput& in) {
  if (player_.done()) {
    for (auto& c : in.instrument) c = sim::InstrumentCommand{};
    in.procedure = sim::ProcedureCommand{};
    return {};
  }
  if (sim::Status s = player_.Advance(world, in); !s) {
    error_ = s.error().message;
    return {DriverStatus::Fail, error_.c_str()};
  }
  return {};
}

void ScriptDriver::Feedback(const sim::StepInput& in, const sim::StepOutput& out, int64_t) {
  sim::FeedbackFrom(in, out, mapper_, feedback_);
}

}  // namespace app::rt
