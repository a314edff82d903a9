//! Documented default settings of the segmenter.
