"""planexec.plan"""
