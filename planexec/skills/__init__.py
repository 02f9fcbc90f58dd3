"""planexec.skills"""
