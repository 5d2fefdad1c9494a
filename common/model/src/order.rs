//! Batch AR order selection (FPE/AIC/BIC): owned by the "fit" engineer.
