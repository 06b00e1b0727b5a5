#!/usr/bin/env bash
# Checks that tools/dependencies.txt (what tools/dev installs) and
# cmake/Dependencies.cmake (what the build finds) name the same libraries.
set -euo pipefail
root=${1:?usage: check_dependencies.sh SOURCE_DIR}
list="$root/tools/dependencies.txt"
cmake_file="$root/cmake/Dependencies.cmake"
status=0

# The find calls, as "kind name" lines.
found=$( {
  grep -oE '^\s*find_package\(\s*[A-Za-z0-9_]+' "$cmake_file" | sed -E 's/.*\(\s*/cmake /'
  grep -oE '^\s*pkg_check_modules\([^)]*\)' "$cmake_file" |
    sed -E 's/^\s*pkg_check_modules\(\s*[A-Za-z0-9_]+//; s/\)//; s/REQUIRED|IMPORTED_TARGET|QUIET//g' |
    tr ' ' '\n' | sed '/^$/d; s/^/pkg-config /'
  grep -oE 'check_include_file(_cxx)?\("[^"]+"' "$cmake_file" | sed -E 's/.*\("/header /; s/"$//'
} | grep -vE '^cmake (PkgConfig|Threads)$' | sort -u)

# The list's entries for libraries (tools are not found by CMake).
listed=$(grep -vE '^\s*(#|$)' "$list" | awk '$2 != "tool" {print $2, $3}' | sort -u)

while read -r entry; do
  [ -n "$entry" ] || continue
  if ! grep -qxF "$entry" <<<"$listed"; then
    echo "cmake/Dependencies.cmake finds '$entry' but tools/dependencies.txt does not list it"
    status=1
  fi
done <<<"$found"
while read -r entry; do
  [ -n "$entry" ] || continue
  if ! grep -qxF "$entry" <<<"$found"; then
    echo "tools/dependencies.txt lists '$entry' but cmake/Dependencies.cmake never finds it"
    status=1
  fi
done <<<"$listed"

# Every listed package must be a real Debian package name (no typos).
while read -r package kind _; do
  if ! [[ "$package" =~ ^[a-z0-9][a-z0-9.+-]+$ ]]; then
    echo "tools/dependencies.txt: '$package' is not a valid Debian package name"
    status=1
  fi
  if [ "$kind" != tool ] && [ "$kind" != cmake ] && [ "$kind" != pkg-config ] && [ "$kind" != header ]; then
    echo "tools/dependencies.txt: '$package' has unknown kind '$kind'"
    status=1
  fi
done < <(grep -vE '^\s*(#|$)' "$list")

count=$(wc -l <<<"$found")
[ $status -eq 0 ] && echo "dependencies: $count find calls, all listed; every listed library is found"
exit $status
