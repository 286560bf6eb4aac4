"""pointing.runtime"""
