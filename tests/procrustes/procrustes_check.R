# Reference values from R's `shapes` for tests/procrustes/test_procrustes_r.c.
# usage: Rscript procrustes_check.R landmarks.txt out.txt [pairs [gpas]]
# landmarks.txt: a line "n k m", then n * k lines of m coordinates (shape
# after shape, landmark after landmark).  out.txt: lines "name v1 v2 ...".
# The first `pairs` shapes (default 4) give the pairwise distances and OPA;
# gpas is a comma-separated list of the procGPA variants to run (default
# all: default,noscale,partial,expomap,reflect,tol).
suppressWarnings(suppressMessages(library(shapes)))
args <- commandArgs(trailingOnly = TRUE)
con <- file(args[1], "r")
dims <- scan(con, what = integer(), n = 3, quiet = TRUE)
vals <- scan(con, what = double(), quiet = TRUE)
close(con)
n <- dims[1]; k <- dims[2]; m <- dims[3]
npairs <- if (length(args) >= 3) min(n, as.integer(args[3])) else min(n, 4)
variants <- if (length(args) >= 4) strsplit(args[4], ",")[[1]] else
  c("default", "noscale", "partial", "expomap", "reflect", "tol")
mat <- matrix(vals, ncol = m, byrow = TRUE)
x <- array(0, c(k, m, n))
for (i in 1:n) x[, , i] <- mat[((i - 1) * k + 1):(i * k), ]
out <- file(args[2], "w")
put <- function(name, v) cat(name, sprintf("%.17g", as.vector(v)), "\n", file = out)
t0 <- proc.time()[["elapsed"]]
# Helmertized (R) against centred (elsa) cross products: the distances are invariant.
helmert_gap <- 0
cen <- function(a) sweep(a, 2, colMeans(a))
for (i in 1:npairs) for (j in 1:npairs) if (i < j) {
  for (rf in c(FALSE, TRUE)) {
    tag <- sprintf("%d_%d_%d", i - 1, j - 1, as.integer(rf))
    r <- riemdist(x[, , i], x[, , j], reflect = rf)
    put(paste0("riemdist_", tag), r)
    put(paste0("full_", tag), procdist(x[, , i], x[, , j], type = "full", reflect = rf))
    put(paste0("partial_", tag), procdist(x[, , i], x[, , j], type = "partial", reflect = rf))
    put(paste0("riemannian_", tag), procdist(x[, , i], x[, , j], type = "Riemannian", reflect = rf))
    put(paste0("sizeandshape_", tag), procdist(x[, , i], x[, , j], type = "sizeandshape", reflect = rf))
    # the same distance from centred (not Helmertized) pre-shapes
    z <- cen(x[, , i]); z <- z / sqrt(sum(z^2))
    w <- cen(x[, , j]); w <- w / sqrt(sum(w^2))
    sv <- svd(t(z) %*% w)$d
    if (!rf && det(t(z) %*% w) < 0) sv[m] <- -sv[m]
    helmert_gap <- max(helmert_gap, abs(acos(min(1, sum(sv))) - r))
  }
  for (sc in c(FALSE, TRUE)) for (rf in c(FALSE, TRUE)) {
    o <- procOPA(x[, , i], x[, , j], scale = sc, reflect = rf)
    tag <- sprintf("%d_%d_%d_%d", i - 1, j - 1, as.integer(sc), as.integer(rf))
    put(paste0("opa_R_", tag), t(o$R))   # t(): row-major on the C side
    put(paste0("opa_s_", tag), o$s)
    put(paste0("opa_OSS_", tag), o$OSS)
    put(paste0("opa_rmsd_", tag), o$rmsd)
  }
}
put("helmert_gap", helmert_gap)
t1 <- proc.time()[["elapsed"]]
gpa <- function(tag, ...) {
  if (!(tag %in% variants)) return(invisible(NULL))
  g <- procGPA(x, ...)
  put(paste0("gpa_", tag, "_mshape"), t(g$mshape))   # k x m row-major
  put(paste0("gpa_", tag, "_rho"), g$rho)
  put(paste0("gpa_", tag, "_size"), g$size)
  put(paste0("gpa_", tag, "_rmsrho"), g$rmsrho)
  put(paste0("gpa_", tag, "_rmsd1"), g$rmsd1)
  put(paste0("gpa_", tag, "_percent"), g$percent)
  put(paste0("gpa_", tag, "_pcasd"), g$pcasd)
  put(paste0("gpa_", tag, "_GSS"), g$GSS)
}
gpa("default")
t2 <- proc.time()[["elapsed"]]
gpa("noscale", scale = FALSE)
gpa("partial", tangentcoords = "partial")
gpa("expomap", tangentcoords = "expomap")
gpa("reflect", reflect = TRUE)
gpa("tol", tol1 = 1e-9, tol2 = 1e-9)
t3 <- proc.time()[["elapsed"]]
put("time_pairs", t1 - t0)
put("time_gpa_default", t2 - t1)
put("time_gpa_rest", t3 - t2)
close(out)
