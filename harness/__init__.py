"""lh_bench.harness"""
