"""ivpc.grammar"""
