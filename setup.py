from setuptools import find_packages, setup

setup(
    name="curiosity_rl",
    version="0.1.0",
    description="Curiosity-driven learning of joint locomotion and manipulation tasks (Schwarke et al., CoRL 2023) "
                "on MuJoCo 4 and rsl_rl",
    packages=find_packages(include=["curiosity_rl", "curiosity_rl.*"]),
    python_requires=">=3.10",
    install_requires=[
        "torch>=2.6",
        "rsl-rl-lib>=5.5,<6",
        # Exactly 4.0.1, the version docs/results were measured under: 4.0.0's box contacts differ (the shipped
        # package policy scores 90.5% there against 93.4% on the same 1000 episodes), and 4.1.0 segfaults in
        # mujoco.batch.Batch.step on a NaN state where 4.0 raises SimulationError (tests/test_faults.py)
        "mujoco==4.0.1",
        "gymnasium>=1.0,<2",
        "tensordict",
        "numpy>=2.0",   # the array API in its main namespace (envs/xp.py)
        "array-api-compat>=1.11,<2",   # torch under the array API's names (envs/xp.py)
        "pyyaml",
        "rerun-sdk>=0.41,<0.42",
        "imageio[ffmpeg]",
        "onnx",
        "matplotlib>=3.8",
    ],
    extras_require={"dev": ["pytest", "ruff>=0.17,<0.18"], "ray": ["ray>=2.40,<3"],
                    "gpu": ["mujoco-warp>=4.0,<4.1", "warp-lang>=1.20,<2"]},
)
