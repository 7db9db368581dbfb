#!/usr/bin/env bash
# Makes the omniloc Python package importable by `python3` (whichever is first on PATH) and by
# Debian's /usr/bin/python3, from this checkout's build tree, without PyPI. Run by
# scripts/setup.sh; idempotent. docs/python.md ("Set-up") explains it.
#
#   scripts/python-setup.sh [BUILD_DIR]      (default: build/release, then build)
#
# The build puts the package in BUILD_DIR/python/omniloc (python/CMakeLists.txt), built for
# Debian's interpreter, which has numpy (python3-numpy). This script writes two path files:
#  - omniloc.pth in Debian's site directory for local packages (/usr/local/lib/python3.X/
#    dist-packages): the build tree's python/ folder;
#  - when `python3` on PATH is another interpreter of the same version (a pyenv one, whose
#    numpy is missing and cannot be fetched), omniloc.pth in its site-packages: the build
#    tree's python/ folder and a folder holding only a link to Debian's numpy
#    (/usr/local/lib/omniloc/python3-debian), so that no other Debian package shadows or joins
#    its own. A python3 of another version is left alone, with a message: the extension is
#    built for one ABI (python3.X).
# Paths in a .pth file that do not exist are skipped, so this may run before the build.
set -euo pipefail
cd "$(dirname "$0")/.."
repo="$(pwd)"
if (($#)); then
  build_dirs=("$(cd "$1" 2> /dev/null && pwd || echo "$repo/$1")")
else
  build_dirs=("$repo/build/release" "$repo/build")
fi
debian_python=/usr/bin/python3
if [[ ! -x $debian_python ]]; then
  echo "python-setup: no $debian_python; the Python bindings are not set up" >&2
  exit 0
fi
sudo_cmd=""
[[ $(id -u) -ne 0 ]] && sudo_cmd="sudo"

pth_lines=""
for dir in "${build_dirs[@]}"; do
  pth_lines+="$dir/python"$'\n'
done

# Debian's interpreter: its local site directory (on its sys.path, created if missing).
debian_version="$($debian_python -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
debian_site="$($debian_python -c 'import sysconfig; print(sysconfig.get_path("purelib"))')"
$sudo_cmd mkdir -p "$debian_site"
printf '%s' "$pth_lines" | $sudo_cmd tee "$debian_site/omniloc.pth" > /dev/null
echo "python-setup: $debian_python ($debian_version) finds omniloc through $debian_site/omniloc.pth"

# The python3 first on PATH, when it is another interpreter.
path_python="$(command -v python3 || true)"
if [[ -z $path_python ]]; then
  exit 0
fi
path_executable="$("$path_python" -c 'import os, sys; print(os.path.realpath(sys.executable))' 2> /dev/null || true)"
if [[ -z $path_executable || $path_executable == "$(realpath "$debian_python")" ]]; then
  exit 0
fi
path_version="$("$path_python" -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2> /dev/null || true)"
if [[ $path_version != "$debian_version" ]]; then
  echo "python-setup: $path_python is Python $path_version; the bindings are built for" \
       "$debian_version ($debian_python): use $debian_python for omniloc" >&2
  exit 0
fi
deps=/usr/local/lib/omniloc/python3-debian
debian_numpy="$($debian_python -c 'import os, numpy; print(os.path.dirname(numpy.__file__))' 2> /dev/null || true)"
if [[ -n $debian_numpy ]]; then
  $sudo_cmd mkdir -p "$deps"
  $sudo_cmd ln -sfn "$debian_numpy" "$deps/numpy"
fi
path_site="$("$path_python" -c 'import sysconfig; print(sysconfig.get_path("purelib"))' 2> /dev/null || true)"
if [[ -z $path_site ]]; then
  echo "python-setup: $path_python does not say where its site-packages is; left alone" >&2
  exit 0
fi
mkdir -p "$path_site" 2> /dev/null || $sudo_cmd mkdir -p "$path_site"
# Its own numpy, if it has one, wins; otherwise (or if what it finds is ours) Debian's.
found_numpy="$("$path_python" -c 'import importlib.util as u, os; s = u.find_spec("numpy"); print(os.path.realpath(s.origin) if s else "")' 2> /dev/null || true)"
numpy_note=""
if [[ -n $debian_numpy && ( -z $found_numpy || $found_numpy == "$debian_numpy"/* ) ]]; then
  pth_lines+="$deps"$'\n'
  numpy_note=" (and Debian's numpy)"
fi
if [[ -w $path_site ]]; then
  printf '%s' "$pth_lines" > "$path_site/omniloc.pth"
else
  printf '%s' "$pth_lines" | $sudo_cmd tee "$path_site/omniloc.pth" > /dev/null
fi
echo "python-setup: $path_python ($path_executable) finds omniloc$numpy_note through" \
     "$path_site/omniloc.pth"
