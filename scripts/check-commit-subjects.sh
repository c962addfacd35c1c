#!/usr/bin/env bash
# Checks commit subjects: at most 72 characters, a layer prefix (`render/cpu: `, `docs: `,
# several as `shading, render: `) and text after it.
#   scripts/check-commit-subjects.sh          every commit of HEAD's history made under the rule
#   scripts/check-commit-subjects.sh BASE     every commit in BASE..HEAD
# A commit is made under the rule when its tree holds this script: older commits, and those
# of branches that had not yet merged it, keep the subjects they were written with. This
# needs no fixed hash or branch name, so a fresh clone checks the same commits as a worktree.
# Merge commits are not checked (git writes their subjects). Exit status 1 when a subject
# breaks the rule, listing each such commit; 2 when BASE is not in this clone's history.
set -euo pipefail
cd "$(dirname "$0")/.."

self="scripts/check-commit-subjects.sh"
if (($# > 0)); then
  if ! git rev-parse -q --verify "$1^{commit}" >/dev/null; then
    echo "check-commit-subjects: $1 is not in this clone's history (a shallow clone?)" >&2
    exit 2
  fi
  commits="$(git rev-list --no-merges "$1..HEAD")"
else
  # One git process answers for every commit: "HASH:path missing" when the tree lacks it.
  commits="$(git rev-list --no-merges HEAD | sed "s|\$|:$self|" \
    | git cat-file --batch-check='%(objectname)' | paste -d' ' <(git rev-list --no-merges HEAD) - \
    | awk '$NF != "missing" { print $1 }')"
fi

bad=0
while IFS=$'\t' read -r hash subject; do
  [[ -n "$hash" ]] || continue
  problems=()
  ((${#subject} > 72)) && problems+=("${#subject} characters")
  [[ "$subject" =~ ^[a-z][a-z0-9_./-]*(,\ [a-z][a-z0-9_./-]*)*:\ [^\ ] ]] || problems+=("no 'layer: ' prefix")
  if ((${#problems[@]})); then
    printf 'check-commit-subjects: %s "%s": %s\n' "${hash:0:10}" "$subject" "$(IFS=';'; echo "${problems[*]}")" >&2
    bad=1
  fi
done < <([[ -z "$commits" ]] || git log --no-walk=unsorted --stdin --format='%H%x09%s' <<<"$commits")
exit "$bad"
