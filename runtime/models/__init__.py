"""pointing.runtime.models"""
