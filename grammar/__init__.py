"""pointing.grammar"""
