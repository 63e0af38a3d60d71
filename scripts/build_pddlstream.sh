#!/bin/sh
# Build caelan/pddlstream with its Fast Downward fork into $1 (outside the source tree).
# Usage: build_pddlstream.sh HOME PDDLSTREAM_REPO PDDLSTREAM_COMMIT DOWNWARD_REPO DOWNWARD_COMMIT
# The repositories may be URLs or local git directories (a mirror); the commits are the ones
# tampddl is tested with. Re-running reuses a finished build.
set -eu
home=$1 ps_repo=$2 ps_commit=$3 fd_repo=$4 fd_commit=$5
case "$home" in *" "*) echo "PDDLSTREAM_HOME must not contain spaces (PDDLStream refuses)" >&2; exit 2;; esac
if [ -x "$home/downward/builds/release/bin/downward" ]; then
    echo "PDDLStream already built in $home"; exit 0
fi
if [ ! -d "$home/.git" ]; then
    git clone --quiet --no-checkout "$ps_repo" "$home"
fi
git -C "$home" checkout --quiet "$ps_commit"
if [ ! -d "$home/downward/.git" ]; then
    rm -rf "$home/downward"
    git clone --quiet --no-checkout "$fd_repo" "$home/downward"
fi
git -C "$home/downward" checkout --quiet "$fd_commit"
cd "$home/downward"
python3 ./build.py release
echo "PDDLStream built in $home; point tampddl at it with PDDLSTREAM_HOME=$home"
