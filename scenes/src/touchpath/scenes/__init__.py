"""The paper's task scenes: ``<name>/scene.xml`` + ``<name>/task.json``, and their loader.

Light on purpose (pydantic, numpy, stdlib): a protocol-only install can import it. See
``scenes/README.md`` for each scene's geometry and ``touchpath.scenes.task`` for the file format.
"""

from touchpath.scenes.task import TaskError, TaskSpec, list_scenes, load_task, scene_xml_path

__all__ = ["TaskError", "TaskSpec", "list_scenes", "load_task", "scene_xml_path"]
