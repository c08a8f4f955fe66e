#!/usr/bin/env bash
# The export rule of docs/packaging.md, checked on the public headers: every function declared
# at namespace scope (not inline, constexpr or a template), every non-template class or struct
# definition and every extern variable in include/niff2/*.hpp carries NIFF2_API, and every header
# that uses NIFF2_API includes "niff2/export.hpp". A declaration that must stay unexported says
# so with a trailing `// no-export`.
#
# This is the quick textual half of the check; the other half is the shared-library build in
# .ci/run, where the CLI and tests/consumer link libniff2_engine.so and fail on a missing export.
# Relies on the clang-format layout: declarations start in column 0, continuation lines indented.
set -euo pipefail
cd "$(dirname "$0")/.."
status=0
for h in include/niff2/*.hpp; do
  [[ $(basename "$h") == export.hpp ]] && continue
  awk -v file="$h" '
    function report(what) { printf "%s:%d: %s without NIFF2_API: %s\n", file, FNR, what, raw; bad = 1 }
    {
      raw = $0
      line = $0
      sub(/\/\/.*/, "", line)                       # comments
      if (raw ~ /\/\/ *no-export/) { next }
      # Braces that are not namespaces: inside them we are in a class, enum or function body.
      if (depth == 0 && line ~ /^[A-Za-z_]/) {
        if (skip) { skip = 0 }                      # the declaration a template line introduced
        else if (line ~ /^template[ <]/) { skip = (line ~ /^template *<[^>]*> *$/) }
        else if (line ~ /^(struct|class) / && line !~ /;[ \t]*$/) {
          if (line !~ /NIFF2_API/) report("class")
        } else if (line ~ /(^| )extern /) {
          if (line !~ /NIFF2_API/) report("extern variable")
        } else if (line ~ /\(/ && line !~ /^(inline|constexpr|consteval|template|using|typedef|friend|static|namespace|enum|struct|class|union|extern)[ <]/) {
          if (line !~ /NIFF2_API/) report("function")
        }
      }
      if (line ~ /NIFF2_API/) uses = 1
      if (line ~ /#include "niff2\/export.hpp"/) includes = 1
      # Track braces, counting namespace braces as depth 0.
      tmp = line
      if (tmp ~ /^namespace [A-Za-z0-9_:]* *\{/) { ns++; sub(/\{/, "", tmp) }
      n_open = gsub(/\{/, "{", tmp); n_close = gsub(/\}/, "}", tmp)
      depth += n_open - n_close
      if (depth < 0) { ns += depth; depth = 0 }     # a namespace closed
    }
    END {
      if (uses && !includes) { printf "%s: uses NIFF2_API but does not include \"niff2/export.hpp\"\n", file; bad = 1 }
      exit bad
    }' "$h" || status=1
done
if ((status)); then
  echo "check-exports: public declarations without NIFF2_API (docs/packaging.md, \"Export rule\")" >&2
else
  echo "check-exports: every public declaration in include/niff2 carries NIFF2_API"
fi
exit $status
