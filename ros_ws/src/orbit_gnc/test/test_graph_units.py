"""DDS-free pieces of the graph: lockstep bookkeeping, domain picking, command lines."""
from orbit_gnc.graph.domain import graph_environment, pick_free_domain_id
from orbit_gnc.ros.lockstep import LockstepGate


def test_gate_collects_rejects_and_times_out():
    g = LockstepGate(['position', 'attitude'], timeout_s=1.0, lost_wait_s=0.1, resend_period_s=0.5)
    g.begin(100, now_s=0.0)
    assert g.offer('position', 99, 'old') == 'stale' and g.offer('position', 101, 'x') == 'future'
    assert g.offer('position', 100, 'u') == 'accepted' and not g.complete()
    assert not g.needs_resend(0.4) and g.needs_resend(0.6) and not g.needs_resend(0.7)  # once
    assert g.expire(0.9) == [] and g.expire(1.0) == ['attitude']
    assert g.complete() and g.received['attitude'] is None and g.timeouts == 1
    g.begin(200, now_s=2.0)  # lost: only lost_wait_s for it now
    g.offer('position', 200, 'u')
    assert g.expire(2.05) == [] and g.expire(2.11) == ['attitude'] and g.timeouts == 1
    g.begin(300, now_s=3.0)
    g.offer('attitude', 300, 't')  # it is back
    assert 'attitude' not in g.lost and g.recoveries == 1


def test_gate_coasts_on_a_gone_controller_at_once_unless_a_respawn_is_awaited():
    g = LockstepGate(['position'], timeout_s=5.0, lost_wait_s=0.2, resend_period_s=0.5)
    g.begin(100, now_s=0.0)
    g.mark_absent(gone=['position'], now_s=0.0)
    assert g.expire(0.0) == ['position'] and not g.holding(0.0)      # no respawn: coast now

    g = LockstepGate(['position'], timeout_s=5.0, lost_wait_s=0.2, resend_period_s=0.5,
                     respawn_wait_s=30.0)
    g.begin(100, now_s=10.0)
    g.mark_absent(gone=['position'], now_s=10.0)
    assert g.holding(39.0) and g.expire(39.0) == []                  # time stands still
    g.mark_absent(gone=['position'], now_s=20.0)                     # still gone: since 10 s
    assert g.expire(40.0) == ['position'] and not g.holding(40.0)    # given up after 30 s
    g.begin(300, now_s=42.0)
    g.mark_absent(gone=[], now_s=42.0)                               # back in the graph
    assert g.offer('position', 300, 'u') == 'accepted' and g.complete() and g.recoveries == 1


def test_gate_coasts_a_step_whose_answer_was_refused_at_the_controllers_pace():
    # An intruder on the topic: the controller's answers are refused, and each one that answers
    # the step coasts it at once, so the plant waits for the controller instead of coasting
    # ahead of it (a backlog of states it would later answer stale).
    g = LockstepGate(['position', 'attitude'], timeout_s=5.0, lost_wait_s=0.2, resend_period_s=0.5)
    g.begin(100, now_s=0.0)
    assert g.expire(1.0) == []                                        # waited for as usual
    assert not g.refused('position', 99) and not g.refused('position', 101)   # not this step's
    assert 'position' not in g.received
    assert g.refused('position', 100) and not g.complete()            # this step's: coast it
    assert not g.refused('position', 100)                             # once
    assert g.offer('attitude', 100, 't') == 'accepted' and g.complete()
    assert g.received == {'position': None, 'attitude': 't'}
    assert g.timeouts == 0 and not g.lost                             # nothing was lost
    g.begin(200, now_s=1.0)
    assert g.offer('position', 200, 'u') == 'accepted'                # the intruder left
    assert g.offer('attitude', 200, 't') == 'accepted' and g.complete()
    assert g.refused('position', 200) is False                        # already answered


def test_authority_holds_judgement_on_a_writer_not_yet_named():
    from types import SimpleNamespace as NS

    from orbit_gnc.ros.authority import PENDING, REFUSED, TRUSTED, UNKNOWN_NODE, CommandAuthority

    writers = [NS(node_name='orbit_mpc_node', node_namespace='/')]
    sub = NS(get_publisher_count=lambda: len(writers))
    node = NS(get_namespace=lambda: '/', get_publishers_info_by_topic=lambda topic: list(writers))
    auth = CommandAuthority(node, {'position': ('/orbit/thrust_cmd', sub, 'orbit_mpc_node', '/')})
    assert auth.judge('position') == TRUSTED
    writers.append(NS(node_name=UNKNOWN_NODE, node_namespace='/'))   # a respawn, not yet named
    assert auth.judge('position') == PENDING and auth.pending() == ['position']
    assert auth.active_intruders() == [] and auth.values()['intruders'] == 'none'
    writers[-1].node_name = 'orbit_mpc_node'                           # named: ours (a duplicate)
    assert auth.judge('position') == TRUSTED and auth.values()['duplicate_sources'] == 1
    writers[-1].node_name = 'stray'                                    # another node: refused
    writers.append(NS(node_name='x', node_namespace='/'))
    assert auth.judge('position') == REFUSED and auth.active_intruders() == ['/stray', '/x']


def test_domain_leases_are_exclusive_and_user_settings_win():
    a, b = pick_free_domain_id(), pick_free_domain_id()
    try:
        assert a.domain_id != b.domain_id and 1 <= a.domain_id <= 101
    finally:
        a.release()
        b.release()
    env, lease = graph_environment(base={'ROS_DOMAIN_ID': '42', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'})
    assert lease is None and env['ROS_DOMAIN_ID'] == '42' and env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'
    env, lease = graph_environment(base={})
    try:
        assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST' and int(env['ROS_DOMAIN_ID']) == lease.domain_id
    finally:
        lease.release()


def test_node_command_lines(tmp_path):
    from orbit_gnc.graph.bringup import RunOptions, node_commands, prepare_scenario

    opts = RunOptions('leo_mpc', 600.0, rate=10.0, bag=str(tmp_path / 'bag'))
    sc = prepare_scenario(opts)
    cmds = dict(node_commands(tmp_path / 'leo_mpc.yaml', sc, opts, tmp_path / 'r.json'))
    assert list(cmds) == ['mcap_recorder_node', 'orbit_mpc_node', 'orbit_sim_node']
    plant = ' '.join(cmds['orbit_sim_node'])
    assert 'mode:=realtime' in plant and 'rate_factor:=10.0' in plant and 'record_node:=mcap_recorder_node' in plant
    assert 'use_sim_time:=true' in ' '.join(cmds['orbit_mpc_node'])
    # real time: a controller that falls behind answers the newest state (law_node state_queue)
    assert 'state_queue:=latest' in ' '.join(cmds['orbit_mpc_node'])
    assert f"output:={tmp_path / 'bag'}" in ' '.join(cmds['mcap_recorder_node'])
    lockstep = RunOptions('leo_mpc', 600.0)
    cmds = dict(node_commands(tmp_path / 'leo_mpc.yaml', prepare_scenario(lockstep), lockstep, tmp_path / 'r.json'))
    assert 'state_queue' not in ' '.join(cmds['orbit_mpc_node'])     # lockstep: every state, in order
