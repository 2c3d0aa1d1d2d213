//! ESLAS motivation layer (paper III-A): drives, well-being and reward
