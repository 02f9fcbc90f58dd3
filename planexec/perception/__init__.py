"""planexec.perception"""
