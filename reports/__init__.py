"""lh_bench.reports"""
