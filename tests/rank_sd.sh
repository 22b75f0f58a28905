# Sourced by tests/bench_digitize.sh and tests/cli/film_scenes.sh: how
# well a reported sd ranks measurements by their true error.

# spearman FILE: Spearman's rho of the two columns of FILE (no ties
# expected: both are continuous).
spearman() {
  sort -g -k1,1 "$1" | awk '{ print NR, $2 }' | sort -g -k2,2 |
    awk '{ x = $1; y = NR; n++; sx += x; sy += y; sxx += x * x; syy += y * y; sxy += x * y }
      END { d = sqrt((sxx - sx * sx / n) * (syy - sy * sy / n))
        printf "%.2f", (d > 0 ? (sxy - sx * sy / n) / d : 0) }'
}

# honest_spearman FILE TMP: the rho an honest sd of FILE's first column
# would give: errors drawn as sd times a normal deviate (seeded), the mean
# of 10 draws.  Where the sds hardly differ from one measurement to the
# next, even an honest sd ranks little: this is the measure of spearman's.
honest_spearman() {
  h="" i=0
  while [ $i -lt 10 ]; do
    awk -v seed=$((i + 1)) 'BEGIN { srand(seed) }
      { u = rand(); v = rand(); if (u < 1e-300) u = 1e-300
        z = sqrt(-2 * log(u)) * cos(6.283185307179586 * v)
        print $1, $1 * (z < 0 ? -z : z) }' "$1" >"$2"
    h="$h $(spearman "$2")"
    i=$((i + 1))
  done
  echo "$h" | awk '{ s = 0; for (i = 1; i <= NF; i++) s += $i; printf "%.2f", s / NF }'
}
