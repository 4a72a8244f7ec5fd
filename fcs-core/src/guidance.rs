//! Park–Deyst–How L1 lateral guidance (paper Eq. 16) and the altitude law (Eq. 17).
