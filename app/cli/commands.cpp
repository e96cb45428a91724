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

static const Command* const kCommands[] = {
    &kAnatomyCommand, &kDevicebenchCommand, &kDevicesCommand, &kHeadlessCommand,
    &kSimulateCommand, &kUiCommand,         &kUiSnapshotCommand,
};

std::span<const Command* const> Commands() { return kCommands; }

}  // namespace app
