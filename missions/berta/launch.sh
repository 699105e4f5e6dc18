#!/bin/bash
#-------------------------------------------------------------------
#  launch.sh   Mission M2 Berta: build the targ_* files with nsplug and
#              launch the shoreside and the two vehicle communities.
#  Usage: ./launch.sh [N | --warp=N] [--just_make | -j] [--help | -h]
#-------------------------------------------------------------------
#  Part 1: Set global var defaults
#-------------------------------------------------------------------
TIME_WARP=1
JUST_MAKE="no"

VNAME1="henry"        # first vehicle
VPORT1="9001"
SHARE_LISTEN1="9301"
START_POS1="0,0"
LOITER_POS1="x=125,y=-50"    # starts in Region-B ...

VNAME2="gilda"        # second vehicle
VPORT2="9002"
SHARE_LISTEN2="9302"
START_POS2="80,0"
LOITER_POS2="x=0,y=-75"      # ... and this one in Region-A: the paths cross

SNAME="shoreside"     # shoreside community
SPORT="9000"
SHORE_LISTEN="9300"

VTYPE="kayak"

#-------------------------------------------------------------------
#  Part 2: Check for and handle command-line arguments
#-------------------------------------------------------------------
for ARGI; do
    if [ "${ARGI}" = "--help" -o "${ARGI}" = "-h" ]; then
        echo "launch.sh [SWITCHES] [time_warp]"
        echo "  N, --warp=N        MOOSTimeWarp (default 1)"
        echo "  --just_make, -j    build the targ_* files, launch nothing"
        echo "  --help, -h         this message"
        exit 0
    elif [ "${ARGI:0:7}" = "--warp=" ]; then
        TIME_WARP="${ARGI#--warp=}"
    elif [ "${ARGI//[^0-9]/}" = "$ARGI" -a "$TIME_WARP" = 1 ]; then
        TIME_WARP=$ARGI
    elif [ "${ARGI}" = "--just_make" -o "${ARGI}" = "-j" -o "${ARGI}" = "--just_build" ]; then
        JUST_MAKE="yes"
    else
        echo "launch.sh: Bad Arg: $ARGI. Exit code 1."
        exit 1
    fi
done

# nsplug resolves #include files against the working directory
cd "$(dirname "$0")" || exit 1

# The real nsplug if it is installed, else ivpc's drop-in replacement
if command -v nsplug >/dev/null 2>&1; then
    NSPLUG="nsplug"
elif command -v ivpc >/dev/null 2>&1; then
    NSPLUG="ivpc nsplug"
else
    echo "launch.sh: neither nsplug nor ivpc is on the PATH. Exit code 1."
    exit 1
fi

#-------------------------------------------------------------------
#  Part 3: Create the .moos and .bhv files
#-------------------------------------------------------------------
# build_vehicle VNAME VPORT SHARE_LISTEN PEER_LISTEN START_POS LOITER_POS
build_vehicle() {
    VNAME=$1; VPORT=$2; SHARE_LISTEN=$3; PEER_LISTEN=$4; START_POS=$5; LOITER_POS=$6

    $NSPLUG meta_vehicle.moos targ_$VNAME.moos -f WARP=$TIME_WARP \
        VNAME=$VNAME              START_POS=$START_POS            \
        VPORT=$VPORT              SHARE_LISTEN=$SHARE_LISTEN      \
        PEER_LISTEN=$PEER_LISTEN  SHORE_LISTEN=$SHORE_LISTEN      \
        VTYPE=$VTYPE || exit 1

    $NSPLUG meta_vehicle.bhv targ_$VNAME.bhv -f VNAME=$VNAME      \
        START_POS=$START_POS      LOITER_POS=$LOITER_POS || exit 1
}

build_vehicle $VNAME1 $VPORT1 $SHARE_LISTEN1 $SHARE_LISTEN2 $START_POS1 $LOITER_POS1
build_vehicle $VNAME2 $VPORT2 $SHARE_LISTEN2 $SHARE_LISTEN1 $START_POS2 $LOITER_POS2

$NSPLUG meta_shoreside.moos targ_shoreside.moos -f WARP=$TIME_WARP \
    VNAME=$SNAME              VPORT=$SPORT                        \
    SHARE_LISTEN=$SHORE_LISTEN                                    \
    VNAME1=$VNAME1            SHARE_LISTEN1=$SHARE_LISTEN1        \
    VNAME2=$VNAME2            SHARE_LISTEN2=$SHARE_LISTEN2 || exit 1

if [ "${JUST_MAKE}" = "yes" ]; then
    echo "Files assembled; nothing launched; exiting per request."
    exit 0
fi

#-------------------------------------------------------------------
#  Part 4: Launch the processes
#-------------------------------------------------------------------
echo "Launching $SNAME MOOS Community. WARP is $TIME_WARP"
pAntler targ_$SNAME.moos >& /dev/null &
PIDS="$!"
sleep 0.5
echo "Launching $VNAME1 MOOS Community. WARP is $TIME_WARP"
pAntler targ_$VNAME1.moos >& /dev/null &
PIDS="$PIDS $!"
sleep 0.5
echo "Launching $VNAME2 MOOS Community. WARP is $TIME_WARP"
pAntler targ_$VNAME2.moos >& /dev/null &
PIDS="$PIDS $!"
echo "Done. Ctrl-C stops the three communities."

trap 'kill $PIDS 2>/dev/null' INT TERM EXIT
wait
