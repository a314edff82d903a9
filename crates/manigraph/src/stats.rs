//! Small statistics shared by the stages.

/// The median of `values` (the upper one for an even count, `values[len / 2]` in sorted
/// order), reordering the slice; 0 for an empty slice.
pub(crate) fn median_in_place(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mid = values.len() / 2;
    *values.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The robust standard deviation `1.4826 · MAD(d)` of `differences` about their median,
/// reordering the slice; 0 for an empty slice.
pub(crate) fn robust_sd_in_place(differences: &mut [f64]) -> f64 {
    let median = median_in_place(differences);
    for d in differences.iter_mut() {
        *d = (*d - median).abs();
    }
    1.4826 * median_in_place(differences)
}
