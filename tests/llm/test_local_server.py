"""The local backend's servers: one per model file and settings in a process, never loaded
here (the SmolLM2 tests load a real one)."""

from llmmap.llm.local_server import LocalModel, shared_server, stop_shared_servers


def test_one_server_per_file_and_settings_until_stopped(tmp_path):
    path = tmp_path / "model.gguf"
    first = shared_server(path, threads=1, context=8192)
    assert shared_server(tmp_path / "." / "model.gguf", 1, 8192) is first
    assert shared_server(path, threads=2, context=8192) is not first
    assert LocalModel(path, threads=1).server is first
    stop_shared_servers()
    assert shared_server(path, threads=1, context=8192) is not first
    stop_shared_servers()
