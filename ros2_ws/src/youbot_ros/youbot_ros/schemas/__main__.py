"""python -m youbot_ros.schemas: write task_config.schema.json again from the declared parameters."""

from youbot_ros.schemas import write_task_config_schema

print(write_task_config_schema())
