"""The host-local domain lock: a second claim is refused naming the holder, and a killed holder
frees the domain (the kernel drops an flock with its process: no stale lock files to clean)."""
import subprocess
import sys
import textwrap

from deltawing_bringup.ros_env import DomainLock


def test_a_held_domain_is_refused_and_freed_when_its_holder_is_killed(tmp_path):
    holder = subprocess.Popen([sys.executable, '-c', textwrap.dedent(f'''
        import sys, time
        from deltawing_bringup.ros_env import DomainLock
        lock = DomainLock(42, {str(tmp_path)!r})
        assert lock.acquire() == ''
        print('held', flush=True)
        time.sleep(60)
        ''')], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == 'held'
        assert DomainLock(42, str(tmp_path)).acquire() == f'launcher pid {holder.pid}'
        other = DomainLock(43, str(tmp_path))
        assert other.acquire() == ''   # another domain is free
        other.release()
    finally:
        holder.kill()
        holder.wait()
    again = DomainLock(42, str(tmp_path))
    assert again.acquire() == ''
    again.release()
