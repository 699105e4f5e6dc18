#!/bin/bash
#  clean.sh   Mission M2 Berta: remove what launch.sh and the apps made.
cd "$(dirname "$0")" || exit 1
rm -f  targ_*.moos targ_*.bhv
rm -rf LOG_* MOOSLog_*
rm -f  *~ .LastOpenedMOOSLogDirectory
