# Google Benchmark programs: each prints absolute figures and the side-by-side ratio it claims.
find_package(benchmark REQUIRED)
