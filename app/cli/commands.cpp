// The table of irsim's commands, in the order `irsim --help` lists them. A new command is a new
// cli/NAME_cmd.cpp defining `extern const Command kNameCommand` plus its two lines here.
#include "cli/command.h"

namespace app {

extern const Command kAnatomyCommand;
extern const Command kDevicesCommand;
extern const Command kDevicebenchCommand;
extern const Command kHeadlessCommand;
extern const Command kSimulateCommand;
extern const Command kUiCommand;
extern const Command kUiSnapshotCommand;
extern const Command kDbCommand;
extern const Command kUserCommand;
extern const Command kAuditCommand;  // user_cmd.cpp
extern const Command kCohortCommand;
extern const Command kAttemptsCommand;
extern const Command kDemoDbCommand;
extern const Command kReportCommand;
extern const Command kRenderCommand;
extern const Command kHapticEmulatorCommand, kLiveCommand;  // issue 14: the real-time loop
extern const Command kExercisesCommand;
extern const Command kFeedbackCommand;
extern const Command kRunCommand;
extern const Command kReplayCommand;
extern const Command kRescoreCommand;
extern const Command kProgressCommand;
extern const Command kUiDriveCommand;
extern const Command kJigsawCommand;  // issue 25: the anatomy jigsaw

static const Command* const kCommands[] = {
    &kAnatomyCommand, &kAttemptsCommand, &kAuditCommand, &kCohortCommand, &kDbCommand,       &kDemoDbCommand,
    &kDevicebenchCommand, &kDevicesCommand, &kExercisesCommand, &kFeedbackCommand, &kHapticEmulatorCommand, &kHeadlessCommand,
    &kJigsawCommand, &kLiveCommand,
    &kProgressCommand, &kRenderCommand, &kReplayCommand, &kReportCommand, &kRescoreCommand, &kRunCommand, &kSimulateCommand,
    &kUiCommand, &kUiDriveCommand, &kUiSnapshotCommand, &kUserCommand,
};

std::span<const Command* const> Commands() { return kCommands; }

}  // namespace app
