"""pointing.lang"""
