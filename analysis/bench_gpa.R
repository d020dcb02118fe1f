# R's procGPA on the landmarks written by bench_gpa.c (same format as
# tests/procrustes/procrustes_check.R); prints its time and results.
# usage: Rscript bench_gpa.R landmarks.txt out.txt
suppressWarnings(suppressMessages(library(shapes)))
args <- commandArgs(trailingOnly = TRUE)
con <- file(args[1], "r")
dims <- scan(con, what = integer(), n = 3, quiet = TRUE)
vals <- scan(con, what = double(), quiet = TRUE)
close(con)
n <- dims[1]; k <- dims[2]; m <- dims[3]
mat <- matrix(vals, ncol = m, byrow = TRUE)
x <- array(0, c(k, m, n))
for (i in 1:n) x[, , i] <- mat[((i - 1) * k + 1):(i * k), ]
rm(vals, mat)
t <- system.time(g <- procGPA(x))[["elapsed"]]
out <- file(args[2], "w")
put <- function(name, v) cat(name, sprintf("%.17g", as.vector(v)), "\n", file = out)
put("seconds", t)
put("rmsrho", g$rmsrho)
put("percent", g$percent[1:min(10, length(g$percent))])
put("rho", g$rho)
put("mshape", t(g$mshape))
close(out)
