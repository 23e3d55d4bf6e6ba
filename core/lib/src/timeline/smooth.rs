//! Zero-phase smoothing for whole files: a running median over pulses, a weighted median
//! and a hold filter over frames (both guided by the spectral moments), then a Gaussian.
//!
//! Why these filters:
//! - The median (over an odd number of pulses) removes isolated outliers, which is what
//!   predictor surfaces produce where training clusters overlap or the pitch tracker
//!   slips, without delaying or rounding real steps (a median passes a step unchanged).
//! - The Gaussian has the smallest time–bandwidth product of any kernel, so for a given
//!   reduction of jitter it smears a real change over the shortest time. Its taps are all
//!   positive, so every output is a convex combination of inputs: smoothing can never
//!   overshoot or leave the parameter range. Applied as a symmetric kernel it has zero
//!   phase: a vowel change is centred where it happens instead of arriving late.
//! - The weighted median over frames ([`median_hold`]) is what steadies real held vowels.
//!   There the per-pulse moments wander across a cluster edge for 50–250 ms at a time,
//!   so the values flip to a neighbouring sound's pose in runs that the pulse median is
//!   too short for and that an average (the hold filter) can only blur, not remove. A
//!   median over a long window drops such a run as long as it carries less than half
//!   the window's weight, yet passes a lasting change of sound exactly: right after the
//!   change the new sound holds the majority. Weighing frames by how close their moments
//!   are keeps short sounds whose moments differ clearly from their neighbours'.

use super::Knot;

/// Median of each parameter over a window of `window` values (odd; 1 leaves the data as
/// is). Near the ends the window shrinks symmetrically so the filter stays centred.
pub(crate) fn median_filter(values: &[[f32; 4]], window: usize) -> Vec<[f32; 4]> {
    let radius = (window / 2).min(15);
    let n = values.len();
    if radius == 0 || n < 3 {
        return values.to_vec();
    }
    let mut out = values.to_vec();
    // The default window of five, away from the ends: all four parameters at once through
    // one sorting network on lanes, which the compiler turns into vector min/max.
    let lanes = radius == 2 && n >= 5;
    if lanes {
        for (o, w) in out[2..n - 2].iter_mut().zip(values.windows(5)) {
            *o = median5_lanes([w[0], w[1], w[2], w[3], w[4]]);
        }
    }
    let mut scratch = [0f32; 31];
    for i in (0..n).filter(|&i| !lanes || i < 2 || i >= n - 2) {
        let r = radius.min(i).min(n - 1 - i);
        for p in 0..4 {
            let w = |k: usize| values[i - r + k][p];
            out[i][p] = match r {
                0 => w(0),
                1 => median3(w(0), w(1), w(2)),
                _ => {
                    let s = &mut scratch[..2 * r + 1];
                    for (k, x) in s.iter_mut().enumerate() {
                        *x = w(k);
                    }
                    s.sort_unstable_by(f32::total_cmp);
                    s[r]
                }
            };
        }
    }
    out
}

/// Median of five on each of four lanes, by a nine-exchange sorting network (branch-free
/// min/max, written out so the five vectors stay in registers).
fn median5_lanes(v: [[f32; 4]; 5]) -> [f32; 4] {
    // Lane-wise min/max as compare-and-select (maps to vector min/max; inputs are finite).
    fn exchange(a: &mut [f32; 4], b: &mut [f32; 4]) {
        let (x, y) = (*a, *b);
        *a = std::array::from_fn(|p| if x[p] < y[p] { x[p] } else { y[p] });
        *b = std::array::from_fn(|p| if x[p] < y[p] { y[p] } else { x[p] });
    }
    let [mut a, mut b, mut c, mut d, mut e] = v;
    exchange(&mut a, &mut b);
    exchange(&mut d, &mut e);
    exchange(&mut c, &mut e);
    exchange(&mut c, &mut d);
    exchange(&mut a, &mut d);
    exchange(&mut a, &mut c);
    exchange(&mut b, &mut e);
    exchange(&mut b, &mut d);
    exchange(&mut b, &mut c);
    c
}

fn median3(a: f32, b: f32, c: f32) -> f32 {
    a.min(b).max(a.max(b).min(c))
}

/// Normalised Gaussian taps for offsets `0..=radius` frames (one side; symmetric).
pub(crate) fn gaussian_taps(sigma_frames: f64) -> Vec<f32> {
    if sigma_frames.is_nan() || sigma_frames <= 0.05 {
        return vec![1.0];
    }
    let radius = (3.0 * sigma_frames).ceil() as usize;
    (0..=radius).map(|k| (-0.5 * (k as f64 / sigma_frames).powi(2)).exp() as f32).collect()
}

/// Convolve with the symmetric kernel `taps` (from [`gaussian_taps`]). At the ends the
/// kernel is cut and renormalised, so an utterance's first and last frames keep their
/// level instead of being pulled towards whatever lies outside it.
pub(crate) fn smooth_symmetric(values: &[[f32; 4]], taps: &[f32]) -> Vec<[f32; 4]> {
    let n = values.len();
    let radius = taps.len() - 1;
    if radius == 0 || n < 2 {
        return values.to_vec();
    }
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let lo = i.saturating_sub(radius);
        let hi = (i + radius).min(n - 1);
        let mut acc = [0f32; 4];
        let mut wsum = 0f32;
        for (j, v) in values.iter().enumerate().take(hi + 1).skip(lo) {
            let w = taps[i.abs_diff(j)];
            wsum += w;
            for p in 0..4 {
                acc[p] += w * v[p];
            }
        }
        for a in acc.iter_mut() {
            *a /= wsum;
        }
        out.push(acc);
    }
    out
}

/// Per frame `first..=last`, the mean spectral moments of the pulses within 50 ms (or
/// half a frame, if longer) of the frame time, which averages out the pulse-to-pulse
/// scatter of the moments; `None` where the frame's own interval holds no pulse (an
/// unvoiced stretch or a pause, which the hold filter leaves alone). `knots` are in
/// time order.
pub(super) fn frame_guides(knots: &[Knot], first: usize, last: usize, fps: f64) -> Vec<Option<[f32; 2]>> {
    let reach = (0.5 / fps).max(0.05);
    let (mut lo, mut hi) = (0, 0);
    let mut sum = [0f64; 2];
    (first..=last)
        .map(|k| {
            let t = k as f64 / fps;
            while hi < knots.len() && knots[hi].t_s <= t + reach {
                sum[0] += f64::from(knots[hi].guide[0]);
                sum[1] += f64::from(knots[hi].guide[1]);
                hi += 1;
            }
            while lo < hi && knots[lo].t_s < t - reach {
                sum[0] -= f64::from(knots[lo].guide[0]);
                sum[1] -= f64::from(knots[lo].guide[1]);
                lo += 1;
            }
            let half = 0.5 / fps;
            let own = knots[lo..hi].iter().any(|x| (x.t_s - t).abs() <= half);
            own.then(|| {
                let n = (hi - lo) as f64;
                [(sum[0] / n) as f32, (sum[1] / n) as f32]
            })
        })
        .collect()
}

/// Per frame with moments, the component-wise median of the moments of the frames within
/// `radius` frames that have them (frames without stay without): the guide of the robust
/// hold. A held vowel's moments wander part-way to a neighbouring cluster for 50–250 ms;
/// in the mean moments of 50 ms a run of that wander looks like a sound of its own and
/// the median over frames keeps it. The median of the guides takes the shorter runs back
/// to the held sound's moments, so they vote with it, while a step of the moments (a real
/// change, or a short sound longer than the median's window) passes unchanged — a mean
/// over a longer reach instead blurs the step and a 150 ms sound lost its votes.
pub(crate) fn median_guides(guides: &[Option<[f32; 2]>], radius: usize) -> Vec<Option<[f32; 2]>> {
    if radius == 0 {
        return guides.to_vec();
    }
    let n = guides.len();
    let mut a = Vec::with_capacity(2 * radius + 1);
    let mut b = Vec::with_capacity(2 * radius + 1);
    (0..n)
        .map(|i| {
            guides[i]?;
            // The default at 24–30 fps, away from the ends and gaps: both moments at once
            // through the five-value network of the pulse median.
            if radius == 2 && i >= 2 && i + 2 < n {
                if let [Some(p), Some(q), Some(r), Some(s), Some(t)] = guides[i - 2..=i + 2] {
                    let lane = |g: [f32; 2]| [g[0], g[1], 0.0, 0.0];
                    let m = median5_lanes([lane(p), lane(q), lane(r), lane(s), lane(t)]);
                    return Some([m[0], m[1]]);
                }
            }
            a.clear();
            b.clear();
            for g in guides[i.saturating_sub(radius)..(i + radius + 1).min(n)].iter().flatten() {
                a.push(g[0]);
                b.push(g[1]);
            }
            let m = a.len() / 2;
            let x = *a.select_nth_unstable_by(m, f32::total_cmp).1;
            let y = *b.select_nth_unstable_by(m, f32::total_cmp).1;
            Some([x, y])
        })
        .collect()
}

/// Largest number of frames one [`median_hold`] window weighs.
const MEDIAN_HOLD_MAX: usize = 63;

/// The robust hold: per frame and parameter, the weighted median of the frames within
/// 2σ (σ = `sigma_frames`), each weighted by a Gaussian of time times a steep function of
/// the distance between the two frames' spectral moments ([`guide_weight`], σ =
/// `guide_sigma`). Only every
/// `stride`-th frame on either side is weighed (the window is symmetric about the frame,
/// so the filter has zero phase); at most [`MEDIAN_HOLD_MAX`] frames per window.
///
/// Every output is one of the inputs, so it stays within their range and never becomes
/// NaN. A step between two held values passes unchanged, and a run of frames that holds
/// less than half of the weight around a frame cannot move it. Frames without moments
/// neither change nor contribute, like in [`hold_filter`].
///
/// The windows of frames `stride` apart differ by one frame in and one out, so each
/// parameter's window is kept sorted as it slides (one insertion and one removal of a
/// few dozen entries per frame) and the median is the first entry at which the
/// weights, added in value order, reach half their sum: no sort and no search of
/// candidates per frame (the per-frame search was half the timeline's time).
pub(crate) fn median_hold(
    values: &[[f32; 4]],
    guides: &[Option<[f32; 2]>],
    sigma_frames: f64,
    guide_sigma: f64,
    stride: usize,
) -> Vec<[f32; 4]> {
    let n = values.len();
    let stride = stride.max(1);
    let reach = ((2.0 * sigma_frames / stride as f64).floor() as usize).min(MEDIAN_HOLD_MAX / 2);
    if n < 2 || reach == 0 {
        return values.to_vec();
    }
    let taps: Vec<f32> =
        (0..=reach).map(|k| (-0.5 * ((k * stride) as f64 / sigma_frames).powi(2)).exp() as f32).collect();
    let inv_s2 = (1.0 / (guide_sigma * guide_sigma)) as f32;
    // Time taps for offsets −reach..=reach.
    let taps_both: Vec<f32> = (0..=2 * reach).map(|k| taps[k.abs_diff(reach)]).collect();
    let mut out = values.to_vec();
    // Per parameter, the window's values sorted, each with its position in the class.
    let mut sorted: [SortedWindow; 4] = std::array::from_fn(|_| SortedWindow::default());
    // Weight of the window's frame at class position qj, at index qj + reach - q.
    let mut w = vec![0f32; 2 * reach + 1];
    let (mut cv, mut cg, mut ch) = (Vec::new(), Vec::new(), Vec::new());
    // Frames r, r + stride, r + 2 stride… (a class) only ever meet each other.
    for r in 0..stride.min(n) {
        // The class's values and moments side by side (frames without moments weigh 0
        // through `ch`, keeping the weight loop free of branches).
        cv.clear();
        cg.clear();
        ch.clear();
        for i in (r..n).step_by(stride) {
            cv.push(values[i]);
            cg.push(guides[i].unwrap_or([0.0; 2]));
            ch.push(if guides[i].is_some() { 1f32 } else { 0.0 });
        }
        let count = cv.len();
        for s in &mut sorted {
            s.len = 0;
        }
        let mut added = 0;
        for q in 0..count {
            // Slide: frame q - reach - 1 goes out, frames up to q + reach come in. The two
            // are one replacement where both have moments, so a window never holds more
            // than 2 reach + 1 entries.
            let mut leaving = q.checked_sub(reach + 1).filter(|&j| ch[j] > 0.0);
            while added < count && added <= q + reach {
                if ch[added] > 0.0 {
                    for (p, s) in sorted.iter_mut().enumerate() {
                        match leaving {
                            Some(j) => s.replace(j as u32, cv[added][p], added as u32),
                            None => s.insert(cv[added][p], added as u32),
                        }
                    }
                    leaving = None;
                }
                added += 1;
            }
            if let Some(j) = leaving {
                for s in &mut sorted {
                    s.remove(j as u32);
                }
            }
            if ch[q] == 0.0 {
                continue;
            }
            let gi = cg[q];
            let lo = q.saturating_sub(reach);
            let hi = (q + reach).min(count - 1);
            let wk = &mut w[lo + reach - q..=hi + reach - q];
            for (((wj, gj), hj), tap) in
                wk.iter_mut().zip(&cg[lo..=hi]).zip(&ch[lo..=hi]).zip(&taps_both[lo + reach - q..])
            {
                let (d0, d1) = (gj[0] - gi[0], gj[1] - gi[1]);
                *wj = hj * tap * guide_weight((d0 * d0 + d1 * d1) * inv_s2);
            }
            let half = 0.5 * wk.iter().sum::<f32>();
            out[r + q * stride] = lower_weighted_medians(&sorted, &w, q.wrapping_sub(reach), half);
        }
    }
    out
}

/// The values of one parameter in a [`median_hold`] window, in ascending order, each with
/// its frame's position in the class. Updated by insertion-sort steps: the window holds
/// a few dozen entries and changes by one in and one out per frame.
struct SortedWindow {
    entries: [(f32, u32); MEDIAN_HOLD_MAX],
    len: usize,
}

impl Default for SortedWindow {
    fn default() -> Self {
        SortedWindow { entries: [(0.0, 0); MEDIAN_HOLD_MAX], len: 0 }
    }
}

impl SortedWindow {
    fn insert(&mut self, x: f32, q: u32) {
        let mut k = self.len;
        while k > 0 && self.entries[k - 1].0 > x {
            self.entries[k] = self.entries[k - 1];
            k -= 1;
        }
        self.entries[k] = (x, q);
        self.len += 1;
    }

    /// Put `(x, q)` in the place of the entry of position `gone`, then move it to its
    /// place in the order: one pass instead of a removal and an insertion.
    fn replace(&mut self, gone: u32, x: f32, q: u32) {
        let e = &mut self.entries[..self.len];
        let Some(mut at) = e.iter().position(|x| x.1 == gone) else {
            self.insert(x, q);
            return;
        };
        while at > 0 && e[at - 1].0 > x {
            e[at] = e[at - 1];
            at -= 1;
        }
        while at + 1 < e.len() && e[at + 1].0 < x {
            e[at] = e[at + 1];
            at += 1;
        }
        e[at] = (x, q);
    }

    fn remove(&mut self, q: u32) {
        let e = &mut self.entries[..self.len];
        if let Some(at) = e.iter().position(|x| x.1 == q) {
            // A plain loop: a few entries, where a memmove call would cost more.
            for k in at + 1..e.len() {
                e[k - 1] = e[k];
            }
            self.len -= 1;
        }
    }
}

/// Per parameter, the first value at which the weights, added in ascending order of
/// value, reach `half`: the lower weighted median. The weight of position `q` is
/// `w[q - first]` (wrapping: `first` is below 0 near the start). Rounding can leave the
/// last sum a hair short of `half` only when the last entry holds the rest of the
/// weight, so the last value answers then.
///
/// The four windows hold the same frames (each in its own order), so their sums run
/// side by side over the whole window and the answer is where each stops being below
/// `half` (the weights are not negative, so the sums only grow): four independent
/// chains of additions and no exit branch to mispredict, where one early-exit scan per
/// parameter waited on each addition and mispredicted its end. The same additions in
/// the same order as the scan, so the same answer.
fn lower_weighted_medians(sorted: &[SortedWindow; 4], w: &[f32], first: usize, half: f32) -> [f32; 4] {
    let len = sorted[0].len;
    debug_assert!(len > 0 && sorted.iter().all(|s| s.len == len));
    let mut acc = [0f32; 4];
    let mut below = [0usize; 4];
    for k in 0..len {
        for p in 0..4 {
            acc[p] += w[(sorted[p].entries[k].1 as usize).wrapping_sub(first)];
            below[p] += usize::from(acc[p] < half);
        }
    }
    std::array::from_fn(|p| sorted[p].entries[below[p].min(len.saturating_sub(1))].0)
}

/// Weight of a vote in [`median_hold`] at squared moment distance `x` (in units of the
/// guide's σ²): e^(−x⁴/2), nearly flat to 0.7σ (0.97 there), e^−½ at σ and under 0.02
/// beyond 1.3σ. A Gaussian (e^(−x/2)) is too soft for what the median must tell apart: a
/// held vowel's moments wander 0.08 kHz (median) from its centre, so its frames must vote
/// together at that distance, while a short sound between neighbours 0.11–0.13 apart (the
/// built-in model's closest clusters) must not be outvoted by them. A Gaussian broad
/// enough for the first (σ 0.1: 0.73 at 0.08) still gives the second's neighbours half a
/// vote (0.55 at 0.11).
#[inline]
fn guide_weight(x: f32) -> f32 {
    let x2 = x * x;
    fast_exp(-0.5 * x2 * x2)
}

/// The hold filter: a bilateral average over frames, weighted by a Gaussian of time
/// (σ = `sigma_frames`, cut at 2.5σ) times a Gaussian of the distance between the
/// frames' spectral moments (σ = `guide_sigma`). Frames without moments neither change
/// nor contribute. Weights are positive, so outputs stay within the range of the
/// inputs; the taps are symmetric about each frame, so it has zero phase. Every
/// neighbour is weighed (sparser sums leaked across changes of sound): 5σ + 1 terms
/// per frame, 46 at 30 fps. The weight of a pair of frames is the same seen from either
/// side, so each pair is weighed once and added to both frames' sums.
pub(crate) fn hold_filter(
    values: &[[f32; 4]],
    guides: &[Option<[f32; 2]>],
    sigma_frames: f64,
    guide_sigma: f64,
) -> Vec<[f32; 4]> {
    let n = values.len();
    if n < 2 || sigma_frames <= 0.05 {
        return values.to_vec();
    }
    let radius = (2.5 * sigma_frames).ceil() as usize;
    let taps: Vec<f32> =
        (0..=radius).map(|k| (-0.5 * (k as f64 / sigma_frames).powi(2)).exp() as f32).collect();
    let inv_g = (-0.5 / (guide_sigma * guide_sigma)) as f32;
    // Frames without moments get weight 0 through `has`, keeping the inner loop free
    // of branches.
    let has: Vec<f32> = guides.iter().map(|g| if g.is_some() { 1.0 } else { 0.0 }).collect();
    let g: Vec<[f32; 2]> = guides.iter().map(|g| g.unwrap_or([0.0; 2])).collect();
    // Each frame's own term (weight has[i] · taps[0] · e⁰).
    let mut acc: Vec<[f32; 4]> = (0..n).map(|i| values[i].map(|v| has[i] * taps[0] * v)).collect();
    let mut wsum: Vec<f32> = (0..n).map(|i| has[i] * taps[0]).collect();
    let mut w = vec![0f32; radius];
    for i in 0..n {
        if has[i] == 0.0 {
            continue;
        }
        let hi = (i + radius).min(n - 1);
        let m = hi - i;
        let gi = g[i];
        // The pair weights of frame i with its m later neighbours, in a loop the
        // compiler can vectorise.
        for ((wk, (gj, hj)), tap) in
            w[..m].iter_mut().zip(g[i + 1..=hi].iter().zip(&has[i + 1..=hi])).zip(&taps[1..])
        {
            let (d0, d1) = (gj[0] - gi[0], gj[1] - gi[1]);
            *wk = hj * tap * fast_exp(inv_g * (d0 * d0 + d1 * d1));
        }
        let vi = values[i];
        let (mut ai, mut si) = (acc[i], wsum[i]);
        for (k, &wk) in w[..m].iter().enumerate() {
            let j = i + 1 + k;
            si += wk;
            wsum[j] += wk;
            for p in 0..4 {
                ai[p] += wk * values[j][p];
                acc[j][p] += wk * vi[p];
            }
        }
        acc[i] = ai;
        wsum[i] = si;
    }
    (0..n).map(|i| if has[i] == 0.0 { values[i] } else { acc[i].map(|a| a / wsum[i]) }).collect()
}

/// `e^x` for `x <= 0`, to about 1e-4 relative (0 below −80 and for NaN): 2^(x log2 e) split
/// into an exponent set directly in the float's bits and a cubic for the fraction.
/// The hold filter evaluates half a million of these for ten minutes of speech; the
/// library `exp` made it the slowest stage. Branch-free, so loops over it vectorise.
#[inline]
fn fast_exp(x: f32) -> f32 {
    // `max` maps NaN to −80 too; `keep` zeroes both that and the true underflow.
    let keep = if x >= -80.0 { 1.0 } else { 0.0 };
    let y = x.max(-80.0) * std::f32::consts::LOG2_E;
    // floor without a libm call or a float-to-int conversion (whose saturation costs
    // half a dozen instructions a lane): adding 1.5 · 2^23 rounds y (|y| < 116) to an
    // integer, which then sits in the low bits of the sum; one step down where that
    // rounded up.
    const ROUND: f32 = 12_582_912.0;
    let shifted = y + ROUND;
    let rounded = shifted - ROUND;
    let up = rounded > y;
    let n = (shifted.to_bits() as i32 - ROUND.to_bits() as i32) - i32::from(up);
    let f = y - (rounded - if up { 1.0 } else { 0.0 });
    // 2^f on [0, 1): minimax cubic.
    let p = 1.0 + f * (0.695_976_1 + f * (0.224_940_4 + f * 0.079_083_5));
    keep * f32::from_bits(((n + 127) as u32) << 23) * p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guide_median_drops_short_runs_and_keeps_steps() {
        let a = Some([1.0, 1.0]);
        let b = Some([1.2, 0.9]);
        // A step, a two-frame run inside a held sound, and a frame without moments.
        let g = vec![a, a, a, a, a, b, b, b, b, b, b, a, a, b, b, a, a, a, None, a, a];
        let m = median_guides(&g, 2);
        assert_eq!(&m[..5], &g[..5], "before the step");
        assert_eq!(&m[5..11], &g[5..11], "a step passes unchanged");
        assert!(m[13..15].iter().all(|x| *x == a), "a run of two frames takes the held moments");
        assert_eq!(m[18], None, "frames without moments stay without");
        assert_eq!(median_guides(&g, 0), g);
    }

    #[test]
    fn small_medians_match_sorting() {
        // Every arrangement of five distinct values, against the sorted middle.
        let base = [0.1f32, 0.7, -0.3, 0.9, 0.2];
        let mut idx = [0usize, 1, 2, 3, 4];
        let mut count = 0;
        permute(&mut idx, 0, &mut |p| {
            let v = [base[p[0]], base[p[1]], base[p[2]], base[p[3]], base[p[4]]];
            // Lanes hold the arrangement, its reverse and two rotations.
            let lanes: [[f32; 4]; 5] =
                std::array::from_fn(|k| [v[k], v[4 - k], v[(k + 1) % 5], v[(k + 3) % 5]]);
            assert_eq!(median5_lanes(lanes), [0.2; 4], "{v:?}");
            assert_eq!(median3(v[0], v[1], v[2]), {
                let mut t = [v[0], v[1], v[2]];
                t.sort_by(f32::total_cmp);
                t[1]
            });
            count += 1;
        });
        assert_eq!(count, 120);
        // Windows above five use the general path.
        let v: Vec<[f32; 4]> = (0..9).map(|i| [((i * 7) % 9) as f32; 4]).collect();
        assert_eq!(median_filter(&v, 7)[4][0], 5.0, "median of 7, 5, 3, 1, 8, 6, 4");
    }

    fn permute(a: &mut [usize; 5], k: usize, f: &mut dyn FnMut(&[usize; 5])) {
        if k == a.len() {
            f(a);
            return;
        }
        for i in k..a.len() {
            a.swap(k, i);
            permute(a, k + 1, f);
            a.swap(k, i);
        }
    }

    #[test]
    fn median_removes_a_spike_and_keeps_a_step() {
        let mut v: Vec<[f32; 4]> = (0..20).map(|i| [if i < 10 { 0.0 } else { 1.0 }; 4]).collect();
        v[4] = [5.0; 4];
        let m = median_filter(&v, 5);
        assert_eq!(m[4], [0.0; 4]);
        for (i, x) in m.iter().enumerate() {
            assert_eq!(x[0], if i < 10 { 0.0 } else { 1.0 }, "frame {i}");
        }
    }

    #[test]
    fn gaussian_preserves_constants_and_bounds() {
        let taps = gaussian_taps(2.3);
        let v = vec![[0.7f32, -0.2, 0.0, 1.0]; 9];
        for x in smooth_symmetric(&v, &taps) {
            for p in 0..4 {
                assert!((x[p] - v[0][p]).abs() < 1e-6);
            }
        }
        let alt: Vec<[f32; 4]> = (0..30).map(|i| [if i % 2 == 0 { 1.0 } else { -1.0 }; 4]).collect();
        for x in smooth_symmetric(&alt, &taps) {
            assert!(x[0].abs() < 0.2 && x[0] <= 1.0 && x[0] >= -1.0);
        }
    }

    #[test]
    fn fast_exp_matches_exp() {
        let mut worst: f32 = 0.0;
        for i in 0..=80_000 {
            let x = -(i as f32) * 0.001;
            let (got, want) = (fast_exp(x), x.exp());
            worst = worst.max((got - want).abs() / want);
        }
        assert!(worst < 2e-4, "relative error {worst}");
        assert_eq!(fast_exp(-100.0), 0.0);
        assert_eq!(fast_exp(0.0), 1.0);
    }

    #[test]
    fn fast_exp_floor_matches_truncation() {
        // The rounding-constant floor against the plain one (truncate, step down for
        // negative fractions), bit for bit, over every input the filters can pass.
        let reference = |x: f32| {
            let keep = if x >= -80.0 { 1.0 } else { 0.0 };
            let y = x.max(-80.0) * std::f32::consts::LOG2_E;
            let t = y as i32;
            let n = t - i32::from((t as f32) > y);
            let f = y - n as f32;
            let p = 1.0 + f * (0.695_976_1 + f * (0.224_940_4 + f * 0.079_083_5));
            keep * f32::from_bits(((n + 127) as u32) << 23) * p
        };
        let grid = (0..=900_000).map(|i| -(i as f32) * 1e-4);
        let edges =
            [-0.0, f32::NAN, f32::NEG_INFINITY, -80.0, -80.000_01, -1e-30, -0.5 / std::f32::consts::LOG2_E];
        // Inputs whose scaled value lands on or next to an integer, where the floor steps.
        let steps = (0..=116).flat_map(|k| {
            let x = -(k as f32) * std::f32::consts::LN_2;
            [x, f32::from_bits(x.to_bits() + 1), f32::from_bits(x.to_bits().saturating_sub(1))]
        });
        for x in grid.chain(edges).chain(steps) {
            assert_eq!(fast_exp(x).to_bits(), reference(x).to_bits(), "{x}");
        }
    }

    #[test]
    fn hold_filter_averages_a_held_sound_and_keeps_a_change() {
        // Values flip pulse to pulse while the moments hold, then the sound changes.
        let values: Vec<[f32; 4]> =
            (0..40).map(|i| if i < 20 { [(i % 2) as f32; 4] } else { [5.0; 4] }).collect();
        let guides: Vec<Option<[f32; 2]>> =
            (0..40).map(|i| Some(if i < 20 { [1.2, 1.0] } else { [2.0, 1.5] })).collect();
        let out = hold_filter(&values, &guides, 4.0, 0.1);
        for (i, v) in out.iter().enumerate() {
            if (3..17).contains(&i) {
                assert!((v[0] - 0.5).abs() < 0.15, "frame {i}: {}", v[0]);
            }
            if i >= 20 {
                assert!((v[0] - 5.0).abs() < 1e-3, "frame {i} mixes across the change: {}", v[0]);
            }
        }
        // Frames without moments are left as they are.
        let mut sparse = guides.clone();
        sparse[10] = None;
        assert_eq!(hold_filter(&values, &sparse, 4.0, 0.1)[10], values[10]);
        let knot = |t_s, g| Knot { t_s, pose: [0.0; 4], guide: [g; 2] };
        let g = frame_guides(&[knot(0.0, 1.0), knot(0.1, 2.0)], 0, 6, 60.0);
        assert_eq!(g[0], Some([1.0, 1.0]));
        assert_eq!(g[1], None, "no pulse within the frame's own interval");
        assert_eq!(g[3], None, "50 ms from both pulses");
        assert_eq!(g[6], Some([2.0, 2.0]));
    }

    /// The weighted median by sorting, for reference.
    fn sorted_weighted_median(values: &[f32], weights: &[f32]) -> f32 {
        let mut pairs: Vec<(f32, f32)> = values.iter().copied().zip(weights.iter().copied()).collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let half = 0.5 * weights.iter().sum::<f32>();
        let mut acc = 0.0;
        for (v, w) in pairs {
            acc += w;
            if acc >= half {
                return v;
            }
        }
        unreachable!("the weights sum to twice half")
    }

    /// [`median_hold`] the slow way: per frame, gather its window and sort it.
    fn naive_median_hold(
        values: &[[f32; 4]],
        guides: &[Option<[f32; 2]>],
        sigma_frames: f64,
        guide_sigma: f64,
        stride: usize,
    ) -> Vec<[f32; 4]> {
        let reach = ((2.0 * sigma_frames / stride as f64).floor() as usize).min(MEDIAN_HOLD_MAX / 2);
        if values.len() < 2 || reach == 0 {
            return values.to_vec();
        }
        let mut out = values.to_vec();
        for (i, o) in out.iter_mut().enumerate() {
            let Some(gi) = guides[i] else { continue };
            let (mut v, mut w) = (Vec::new(), Vec::new());
            for j in (i % stride..values.len()).step_by(stride).filter(|j| j.abs_diff(i) <= reach * stride) {
                let Some(gj) = guides[j] else { continue };
                let tap = (-0.5 * (j.abs_diff(i) as f64 / sigma_frames).powi(2)).exp() as f32;
                let (d0, d1) = (gj[0] - gi[0], gj[1] - gi[1]);
                w.push(tap * guide_weight((d0 * d0 + d1 * d1) * (1.0 / (guide_sigma * guide_sigma)) as f32));
                v.push(values[j]);
            }
            for p in 0..4 {
                let column: Vec<f32> = v.iter().map(|x| x[p]).collect();
                o[p] = sorted_weighted_median(&column, &w);
            }
        }
        out
    }

    proptest::proptest! {
        #[test]
        fn median_hold_matches_sorting_each_window(
            // Values on a coarse grid, so ties occur too.
            values in proptest::collection::vec(proptest::array::uniform4(0u8..9), 0..150),
            moments in proptest::collection::vec(proptest::option::weighted(0.85, (0.5f32..2.0, 0.1f32..1.0)), 150),
            sigma_frames in 0.0f64..30.0,
            guide_sigma in 0.01f64..1.0,
            stride in 1usize..5,
        ) {
            let values: Vec<[f32; 4]> = values.iter().map(|v| v.map(|x| f32::from(x) / 8.0)).collect();
            let guides: Vec<Option<[f32; 2]>> =
                moments[..values.len()].iter().map(|m| m.map(|(a, b)| [a, b])).collect();
            let fast = median_hold(&values, &guides, sigma_frames, guide_sigma, stride);
            let slow = naive_median_hold(&values, &guides, sigma_frames, guide_sigma, stride);
            // Sums in another order may round a tie with half the weight either way.
            let differ = fast.iter().zip(&slow).filter(|(a, b)| a != b).count();
            proptest::prop_assert!(differ <= values.len() / 50, "{differ} frames differ");
        }
    }

    /// Frames with the same moments throughout, as in a held vowel.
    fn held(n: usize) -> Vec<Option<[f32; 2]>> {
        vec![Some([1.2, 0.4]); n]
    }

    #[test]
    fn median_hold_keeps_a_step_exactly_and_drops_a_short_run() {
        // A step between two held values, with the moments holding too (the hard case:
        // nothing but the majority tells the sides apart).
        let step: Vec<[f32; 4]> = (0..60).map(|i| [if i < 30 { 0.0 } else { 1.0 }; 4]).collect();
        for stride in [1, 2, 4] {
            assert_eq!(median_hold(&step, &held(60), 9.0, 0.05, stride), step, "stride {stride}");
        }
        // A single outlier and a run of five frames (167 ms at 30 fps) inside a held value
        // are removed without a trace.
        let mut v = vec![[0.3f32, -0.2, 0.5, 0.0]; 60];
        v[12] = [1.0, 0.9, -1.0, 1.0];
        for x in &mut v[35..40] {
            *x = [0.9, -0.75, 1.0, 0.2];
        }
        for (i, x) in median_hold(&v, &held(60), 9.0, 0.05, 2).iter().enumerate() {
            assert_eq!(*x, [0.3, -0.2, 0.5, 0.0], "frame {i}");
        }
    }

    #[test]
    fn median_hold_keeps_a_short_sound_with_its_own_moments() {
        // The same five-frame run, but its moments are those of another sound 0.2 away:
        // it is a sound, not a wander, and stays.
        let mut v = vec![[0.3f32, -0.2, 0.5, 0.0]; 60];
        let mut g = held(60);
        for i in 35..40 {
            v[i] = [0.9, -0.75, 1.0, 0.2];
            g[i] = Some([1.4, 0.4]);
        }
        assert_eq!(median_hold(&v, &g, 9.0, 0.05, 2), v);
        // Frames without moments are left alone and do not vote.
        g[10] = None;
        v[10] = [1.0; 4];
        let out = median_hold(&v, &g, 9.0, 0.05, 1);
        assert_eq!(out[10], [1.0; 4]);
        assert_eq!(out[9], v[9]);
    }

    #[test]
    fn median_hold_is_zero_phase() {
        // Reversing time reverses the output (up to ties at the exact middle of a step).
        let v: Vec<[f32; 4]> =
            (0..50).map(|i| [((i * 37) % 11) as f32 / 11.0, (i % 3) as f32, 0.5, (i / 10) as f32]).collect();
        let g: Vec<Option<[f32; 2]>> = (0..50).map(|i| Some([1.0 + 0.01 * (i % 7) as f32, 0.3])).collect();
        let forward = median_hold(&v, &g, 6.0, 0.05, 1);
        let (mut rv, mut rg) = (v.clone(), g.clone());
        rv.reverse();
        rg.reverse();
        let mut backward = median_hold(&rv, &rg, 6.0, 0.05, 1);
        backward.reverse();
        let same = forward.iter().zip(&backward).filter(|(a, b)| a == b).count();
        assert!(same >= 45, "only {same} of 50 frames agree");
    }

    proptest::proptest! {
        #[test]
        fn median_hold_outputs_are_inputs(
            values in proptest::collection::vec(proptest::array::uniform4(-1.0f32..=1.0), 0..120),
            moments in proptest::collection::vec(proptest::option::weighted(0.9, (0.5f32..2.0, 0.1f32..1.0)), 120),
            sigma_frames in 0.0f64..40.0,
            guide_sigma in 0.001f64..5.0,
            stride in 1usize..9,
        ) {
            let guides: Vec<Option<[f32; 2]>> =
                moments[..values.len()].iter().map(|m| m.map(|(a, b)| [a, b])).collect();
            let out = median_hold(&values, &guides, sigma_frames, guide_sigma, stride);
            proptest::prop_assert_eq!(out.len(), values.len());
            for ((o, x), g) in out.iter().zip(&values).zip(&guides) {
                if g.is_none() {
                    proptest::prop_assert_eq!(o, x);
                }
                for p in 0..4 {
                    // Every output is one of the parameter's inputs: finite and in range.
                    proptest::prop_assert!(values.iter().any(|v| v[p] == o[p]), "{} is no input", o[p]);
                    proptest::prop_assert!(o[p].is_finite());
                }
                if o != x {
                    proptest::prop_assert!(sigma_frames >= 0.5 * stride as f64);
                }
            }
        }
    }

    #[test]
    fn gaussian_is_symmetric_about_a_step() {
        // Zero phase: the 50 % point of a smoothed step stays between the two frames.
        let v: Vec<[f32; 4]> = (0..40).map(|i| [if i < 20 { 0.0 } else { 1.0 }; 4]).collect();
        let s = smooth_symmetric(&v, &gaussian_taps(3.0));
        assert!((s[19][0] + s[20][0] - 1.0).abs() < 1e-5);
    }
}
