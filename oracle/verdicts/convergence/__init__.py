"""`vpt converge`: error against run time and sample count, and the error-curve statistics (MSE,
relMSE, bias floor, slopes) it reports."""
