# Sourced by tests/bench_digitize.sh, tests/cli/film_scenes.sh and
# tests/cli/film_pipeline.sh: a digitized take beside kip-synth's truth.

# take_rows ANGLES TRUTH: one line per frame, space-separated: phi theta
# psi as measured, their sds and reasons (nan where ANGLES has no such
# column), the truth's phi theta psi (rad), and the visible fraction of
# the tapes each angle is measured from (the truth of kip-synth
# --visibility: the arm's two tapes' mean for phi, the least of it and
# the torso's for theta, of those and the legs' for psi), and the same
# tapes' smear over the exposure in tape widths (the most of theirs;
# nan where the truth has no smear_* columns).
take_rows() {
  awk -F'\t' '
    BEGIN { nm[1] = "phi"; nm[2] = "theta"; nm[3] = "psi" }
    FNR == 1 { file++ }
    /^endheader/ { hdr[file] = FNR + 1; next }
    hdr[file] && FNR == hdr[file] { for (i = 1; i <= NF; i++) col[file, $i] = i; next }
    hdr[file] && FNR > hdr[file] {
      r = FNR - hdr[file] - 1
      if (file == 1) {
        rows = r + 1
        for (k = 1; k <= 3; k++) {
          m[r, k] = $(col[1, nm[k]])
          sd[r, k] = col[1, nm[k] "_sd"] ? $(col[1, nm[k] "_sd"]) : "nan"
          rs[r, k] = col[1, nm[k] "_reason"] ? $(col[1, nm[k] "_reason"]) : "nan"
        }
      } else {
        for (k = 1; k <= 3; k++) t[r, k] = $(col[2, nm[k]])
        va = ($(col[2, "vis_lower_arm"]) + $(col[2, "vis_upper_arm"])) / 2
        vt = $(col[2, "vis_torso"]); vl = $(col[2, "vis_legs"])
        vis[r, 1] = va; vis[r, 2] = va < vt ? va : vt
        vis[r, 3] = vis[r, 2] < vl ? vis[r, 2] : vl
        if (col[2, "smear_legs"]) {
          sa = $(col[2, "smear_lower_arm"]); su = $(col[2, "smear_upper_arm"])
          sm[r, 1] = sa > su ? sa : su
          st = $(col[2, "smear_torso"]); sm[r, 2] = sm[r, 1] > st ? sm[r, 1] : st
          sl = $(col[2, "smear_legs"]); sm[r, 3] = sm[r, 2] > sl ? sm[r, 2] : sl
        } else
          sm[r, 1] = sm[r, 2] = sm[r, 3] = "nan"
      }
    }
    END {
      for (r = 0; r < rows; r++) {
        for (k = 1; k <= 3; k++) printf "%s ", m[r, k]
        for (k = 1; k <= 3; k++) printf "%s ", sd[r, k]
        for (k = 1; k <= 3; k++) printf "%s ", rs[r, k]
        for (k = 1; k <= 3; k++) printf "%s ", t[r, k]
        printf "%.17g %.17g %.17g %s %s %s\n", vis[r, 1], vis[r, 2], vis[r, 3], sm[r, 1], sm[r, 2], sm[r, 3]
      }
    }' "$1" "$2"
}

# take_score ANGLES TRUTH: the valid phi, theta and psi's RMS error
# (degrees; 99 where none is valid), how many frames each is valid in, and
# how many valid angles are more than a degree off.
take_score() {
  take_rows "$1" "$2" | awk '{ for (k = 1; k <= 3; k++) if ($(6 + k) == 0) {
      n[k]++; e = $k - $(9 + k); s[k] += e * e; if (e * e > (1 / 57.29578)^2) bad++ } }
    END { for (k = 1; k <= 3; k++) printf "%.4f ", n[k] ? sqrt(s[k] / n[k]) * 57.29578 : 99
      printf "%d %d %d %d\n", n[1], n[2], n[3], bad }'
}
