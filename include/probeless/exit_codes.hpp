// The exit codes of probelessd and probeless, chosen from sysexits(3) so that a
// supervisor can tell "fix the configuration" from "try again". The systemd
// unit lists the ones a restart cannot cure in RestartPreventExitStatus=.
// docs/service.md has the table.
#pragma once

namespace probeless {

enum ExitCode : int {
  kExitOk = 0,           // a replay finished, or a stop was asked for (SIGTERM/SIGINT)
  kExitFailure = 1,      // an unexpected failure (a bug or an unknown condition): restart
  kExitUsage = 64,       // EX_USAGE: bad command line
  kExitNoInput = 66,     // EX_NOINPUT: the source is missing or delivered no usable frame
  kExitCantCreate = 73,  // EX_CANTCREAT: the socket cannot be created (directory, address in use)
  kExitIoError = 74,     // EX_IOERR: reading the source failed mid-run (a replay pass unreadable)
  kExitConfig = 78,      // EX_CONFIG: the configuration is invalid; restarting will not help
};

}  // namespace probeless
