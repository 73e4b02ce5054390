"""lh_bench.tasks"""
