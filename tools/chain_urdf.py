"""The serial chain used by the linearization benchmarks (tools/bench_python.py,
tools/bench_scaling.py, tools/linearize_memory.py), the same as in
crates/luenberger-robot/examples/time_linearize_chain.rs: axes alternating z and y, 0.1 m apart,
1 kg links, damping 0.1. No dependencies, so every script can import it."""


def chain_urdf(links: int) -> str:
    """A serial chain of `links` revolute joints (axes alternating z, y), 0.1 m apart, 1 kg links."""
    parts = ['<robot name="chain">', '<link name="base"/>']
    parent = "base"
    for i in range(1, links + 1):
        axis = "0 0 1" if i % 2 else "0 1 0"
        parts.append(f'<link name="l{i}"><inertial><origin xyz="0 0 0.05"/><mass value="1"/>'
                     f'<inertia ixx="0.01" iyy="0.01" izz="0.005" ixy="0" ixz="0" iyz="0"/></inertial></link>')
        parts.append(f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
                     f'<origin xyz="0 0 0.1"/><axis xyz="{axis}"/>'
                     f'<limit lower="-3" upper="3" effort="100" velocity="10"/><dynamics damping="0.1"/></joint>')
        parent = f"l{i}"
    parts.append("</robot>")
    return "\n".join(parts)
