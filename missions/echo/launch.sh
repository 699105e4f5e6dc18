#!/bin/bash
#-------------------------------------------------------------------
#  launch.sh   Mission S5 Echo: launch the one vehicle community.
#  Usage: ./launch.sh [N | --warp=N] [--help | -h]
#-------------------------------------------------------------------
TIME_WARP=1
MISSION_FILE="echo.moos"

for ARGI; do
    if [ "${ARGI}" = "--help" -o "${ARGI}" = "-h" ]; then
        echo "launch.sh [N | --warp=N]   (MOOSTimeWarp, default 1)"
        exit 0
    elif [ "${ARGI:0:7}" = "--warp=" ]; then
        TIME_WARP="${ARGI#--warp=}"
    elif [ "${ARGI//[^0-9]/}" = "$ARGI" ]; then
        TIME_WARP=$ARGI
    else
        echo "launch.sh: Bad Arg: $ARGI"
        exit 1
    fi
done

cd "$(dirname "$0")" || exit 1
echo "Launching $MISSION_FILE with MOOSTimeWarp=$TIME_WARP"
pAntler "$MISSION_FILE" --MOOSTimeWarp="$TIME_WARP"
