# Sourced by the 3D studies' run.sh scripts: study_binary ROOT COMMIT prints
# the path of the rubble binary built from COMMIT (a study's runs are those
# of one binary), checking the commit out into ROOT/build/study-COMMIT/src
# and building rubble there the first time.
study_binary() {
  src=$1/build/study-$2/src
  if [ ! -x "$src/build/release/apps/rubble" ]; then
    rm -rf "$src"
    git -C "$1" worktree prune
    git -C "$1" worktree add --detach "$src" "$2" >&2
    (cd "$src" && cmake --preset release >/dev/null &&
      cmake --build --preset release -j2 --target rubble_cli >&2)
  fi
  echo "$src/build/release/apps/rubble"
}
