"""pointing.lang.library"""
