"""lh_bench.agents"""
