//! ESLAS skill layer, AMAF (paper III-C, IV): learned basic and complex actions
