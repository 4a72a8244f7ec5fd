//! Deformed reference-line reconstruction from strain-sensor curvatures.
