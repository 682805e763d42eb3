"""The digital twin's ROS-free side (issue #17, docs/twin.md): residuals of the measured records
against the model's predicted records (residuals.py) and their run summary and figure (report.py)."""
